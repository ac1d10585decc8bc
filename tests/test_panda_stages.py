"""The Panda scenario through every stage on tiny budgets, params composed from conf/ as
`dvc exp run -S scenario=panda` does: rule demonstrators, replay-decided `transferable`, and the
success rate of the target arm in the metrics."""

import json

import numpy as np
import pytest
from conftest import run_stage
from test_mujoco_stages import TINY_REST

from oodil.config.compose import compose
from oodil.data import read_demos

pytestmark = pytest.mark.slow  # stage scripts in subprocesses: `pytest -m "not slow"` skips them


def test_panda_runs_end_to_end(tmp_path):
    params = compose(["scenario=panda", "demos.fraction=0.0003", "experts.eval_episodes=2",
                      "panda.max_episode_steps=120", *TINY_REST,
                      "methods=[ours,naive_gail,fmdp]", "baselines.fmdp_steps=256"])
    assert params["source_names"] == ["joint_1", "joint_4", "joint_6"]
    for source in params["source_names"]:
        run = run_stage(tmp_path, "experts", params, source)
        assert run.returncode == 0, run.stderr
    report = json.loads((tmp_path / "data/models/experts/joint_6/expert.json").read_text())
    assert report["kind"] == "rule" and report["evaluation"]["success_rate"] == 1.0
    run = run_stage(tmp_path, "demos", params)
    assert run.returncode == 0, run.stderr
    demos = read_demos(tmp_path / "data/demos/demos.parquet", obs_dim=6)
    assert set(demos.source) == {"joint_1", "joint_4", "joint_6"}
    assert demos.sim_state.shape[1] == 27
    # the straight pushes replay on the target arm; the swings out to the side do not, nor do
    # the elbow-held arm's pushes with the hand turned back
    assert demos.transferable[demos.source == "joint_1"].mean() >= 0.5
    assert not demos.transferable[demos.source != "joint_1"].any()
    assert (tmp_path / "data/plots/demos.png").stat().st_size > 20_000
    for stage in ("cluster", "transfer", "imitate", "evaluate"):
        run = run_stage(tmp_path, stage, params)
        assert run.returncode == 0, f"{stage}: {run.stderr}"
    metrics = json.loads((tmp_path / "data/metrics/evaluate.json").read_text())["methods"]
    assert set(metrics) == {"ours", "naive_gail", "fmdp"}  # the Panda grid's methods
    assert all(0.0 <= r["success_rate"] <= 1.0 and np.isfinite(r["return_mean"])
               for r in metrics.values())


def test_an_arm_that_cannot_push_is_named(tmp_path):
    params = compose(["scenario=panda", "demos.fraction=0.0003", "experts.eval_episodes=1",
                      "panda.max_episode_steps=100", "~panda.sources.joint_4.held"])
    for source in params["source_names"]:
        run = run_stage(tmp_path, "experts", params, source)
        assert run.returncode == 0, run.stderr  # the elbow at home: evaluated, and fails
    assert json.loads((tmp_path / "data/models/experts/joint_4/expert.json").read_text()
                      )["evaluation"]["success_rate"] == 0.0
    run = run_stage(tmp_path, "demos", params)
    assert run.returncode != 0
    assert "joint_4" in run.stderr and "never reaches the goal" in run.stderr
