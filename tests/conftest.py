"""Shared fixtures: small hand-made demonstration tables and the repository root."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import torch

REPO = Path(__file__).resolve().parents[1]

torch.set_num_threads(1)  # one thread each: bit-for-bit checks alike with or without workers


def make_table(lengths=(5, 4, 6), obs_dim=3, seed=0, **overrides) -> pa.Table:
    """A valid demonstrations table with the given trajectory lengths (states)."""
    rng = np.random.default_rng(seed)
    tid = np.repeat(np.arange(len(lengths)) + 10, lengths)
    t = np.concatenate([np.arange(n) for n in lengths]).astype(np.int32)
    obs = rng.normal(size=(len(tid), obs_dim)).astype(np.float32)
    cols = {
        "traj_id": pa.array(tid, pa.int64()),
        "t": pa.array(t, pa.int32()),
        "obs": pa.FixedSizeListArray.from_arrays(pa.array(obs.reshape(-1)), obs_dim),
        "source": pa.array(np.repeat([f"s{i % 2}" for i in range(len(lengths))], lengths)),
    }
    cols.update(overrides)
    return pa.table(cols)


class FailsOnItsThirdCall:
    """A policy that acts as ``act`` twice, then raises."""

    def __init__(self, act):
        self.act, self.calls = act, 0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        self.calls += 1
        if self.calls == 3:
            raise RuntimeError("a policy that fails")
        return self.act(obs)


@pytest.fixture
def repo() -> Path:
    return REPO


def tiny_params(**overrides) -> dict:
    """params.yaml with tiny budgets, for running stages in a few seconds."""
    import yaml

    params = yaml.safe_load((REPO / "params.yaml").read_text())
    params["demos"]["fraction"] = 0.002
    params["cluster"].update(hidden=32, batch_size=32, pretrain_iters=10, joint_iters=20,
                             n_clusters=4)
    params["transfer"]["gail"] = {}  # the per-cluster GAILs take the tests' gail settings too
    for key, value in overrides.items():
        node = params
        *parents, leaf = key.split(".")
        for p in parents:
            node = node[p]
        node[leaf] = value
    return params


def run_stage(workdir: Path, stage: str, params: dict | None = None, *args: str):
    """Run ``stages/<stage>.py [args]`` as DVC would, in ``workdir`` with the given params."""
    import subprocess
    import sys

    import yaml

    if params is not None:
        (workdir / "params.yaml").write_text(yaml.safe_dump(params))
    if stage == "demos":
        _provide_driving_experts(workdir)
    return subprocess.run([sys.executable, str(REPO / "stages" / f"{stage}.py"), *args],
                          cwd=workdir,
                          capture_output=True, text=True)


_RULE_EXPERTS: dict[str, Path] = {}


def _provide_driving_experts(workdir: Path) -> None:
    """The demos stage reads the experts stages' reports: for a Driving run without them, copy
    the rule evaluations of the default sources (made once per test session)."""
    import atexit
    import shutil
    import tempfile

    import yaml

    params = yaml.safe_load((workdir / "params.yaml").read_text())
    target = workdir / "data/models/experts"
    if params.get("scenario") != "driving" or target.exists():
        return
    if "dir" not in _RULE_EXPERTS:
        built = Path(tempfile.mkdtemp(prefix="oodil-rule-experts-"))
        atexit.register(shutil.rmtree, built, ignore_errors=True)  # one per session, not kept
        (built / "params.yaml").write_text(yaml.safe_dump(tiny_params()))
        for name in params["source_names"]:
            run = run_stage(built, "experts", None, name)
            assert run.returncode == 0, run.stderr
        _RULE_EXPERTS["dir"] = built / "data/models/experts"
    shutil.copytree(_RULE_EXPERTS["dir"], target)
