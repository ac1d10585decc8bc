"""A weighting method is one module: registered from one file, it runs through the transfer,
imitate and evaluate stages with nothing else changed."""

from __future__ import annotations

import json
import runpy
import signal

import numpy as np
import pytest
from conftest import REPO, run_stage, tiny_params

from oodil.data import read_demos, read_weights
from oodil.weighting import registry


@pytest.fixture
def toy_registered():
    import toy_method

    (method,) = toy_method.METHODS
    registry.register(method)
    try:
        yield method
    finally:
        registry.WEIGHT_METHODS.pop(method.name, None)


def _stage_in_process(stage: str, monkeypatch, workdir) -> None:
    """The stage script run as DVC would, but in this process, where the toy is registered."""
    monkeypatch.chdir(workdir)
    monkeypatch.setenv("OODIL_DEBUG", "1")  # a failure raises with its traceback
    handler = signal.getsignal(signal.SIGTERM)  # the stage runner sets its own
    try:
        runpy.run_path(str(REPO / "stages" / f"{stage}.py"), run_name="__main__")
    finally:
        signal.signal(signal.SIGTERM, handler)


@pytest.mark.slow
def test_a_method_from_one_file_runs_through_transfer_imitate_and_evaluate(
        toy_registered, tmp_path, monkeypatch):
    params = tiny_params(**{
        "methods": ["shortest", "naive_gail"], "n_workers": 1, "imitate.steps": 1024,
        "imitate.eval_every": 0, "imitate.seeds": [0], "evaluate.episodes": 2,
        "gail.n_envs": 4, "gail.n_steps": 64, "gail.batch_size": 128, "gail.n_epochs": 1})
    for stage in ("demos", "cluster"):
        run = run_stage(tmp_path, stage, params)
        assert run.returncode == 0, f"{stage}: {run.stderr}"
    for stage in ("transfer", "imitate", "evaluate"):
        _stage_in_process(stage, monkeypatch, tmp_path)
    demos = read_demos(tmp_path / "data/demos/demos.parquet")
    lengths = np.diff(demos.offsets)
    _, traj = demos.transition_index()
    weights = read_weights(tmp_path / "data/weights/shortest.parquet").weight
    expected = (lengths[None, :] >= lengths[:, None]).mean(axis=1)[traj]
    np.testing.assert_allclose(weights, expected, rtol=1e-6)
    assert (tmp_path / "data/models/policy/shortest/seed_0.zip").is_file()
    evaluate = json.loads((tmp_path / "data/metrics/evaluate.json").read_text())
    assert set(evaluate["methods"]) == {"shortest", "naive_gail"}
    assert evaluate["methods"]["shortest"]["return_mean"] is not None


def test_the_registry_refuses_a_name_taken_a_role_held_or_a_need_unknown(toy_registered):
    from dataclasses import replace

    with pytest.raises(ValueError, match="registered already"):
        registry.register(toy_registered)
    with pytest.raises(ValueError, match="role 'proposed' is ours's"):
        registry.register(replace(toy_registered, name="other", role="proposed"))
    with pytest.raises(ValueError, match="needs \\['nowhere'\\]"):
        registry.register(replace(toy_registered, name="other", needs=("nowhere",)))
    with pytest.raises(ValueError, match="unknown methods \\['nowhere'\\]"):
        registry.check_methods(["nowhere"])
