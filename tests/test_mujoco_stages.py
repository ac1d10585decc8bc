"""The MuJoCo scenarios through the stages on tiny budgets: experts, demos, and (Hopper) the
rest of the pipeline, with params composed from conf/ as `dvc exp run -S scenario=...` does."""

import json

import numpy as np
import pytest
from conftest import run_stage

from oodil.config.compose import compose
from oodil.data import read_demos
from oodil.data.weights import read_weights

pytestmark = pytest.mark.slow  # stage scripts in subprocesses: `pytest -m "not slow"` skips them

TINY_EXPERT = ["experts.steps=512", "experts.n_envs=2", "experts.n_steps=128",
               "experts.batch_size=128", "experts.n_critic_updates=1", "experts.eval_episodes=2",
               "experts.policy_hidden=[16,16]", "demos.fraction=0.01"]
TINY_REST = ["cluster.n_clusters=2", "cluster.hidden=16", "cluster.pretrain_iters=5",
             "cluster.joint_iters=10", "cluster.batch_size=8", "transfer.steps=512",
             "imitate.steps=512", "imitate.eval_every=256", "imitate.eval_episodes=2",
             "imitate.seeds=[0]", "evaluate.episodes=2", "gail.n_envs=4", "gail.n_steps=64",
             "gail.batch_size=128", "gail.n_epochs=1", "gail.disc_updates=2", "n_workers=1",
             "methods=[ours,naive_gail]"]


def tiny(name: str, *extra: str) -> dict:
    """The scenario on tiny budgets; a source's own ``expert.steps`` (Walker2d's 2M) shrinks too,
    since it replaces ``experts.steps`` for that source."""
    params = compose([f"scenario={name}", *TINY_EXPERT, f"{name}.demo_steps=40",
                      f"{name}.max_episode_steps=40", *extra])
    for source in params[name]["sources"].values():
        if "steps" in (source.get("expert") or {}):
            source["expert"]["steps"] = 512
    return params


def make_pool(work, params: dict) -> None:
    for source in params["source_names"]:
        run = run_stage(work, "experts", params, source)
        assert run.returncode == 0, run.stderr
    run = run_stage(work, "demos", params)
    assert run.returncode == 0, run.stderr


def run_rest(work, params: dict) -> dict:
    for stage in ("cluster", "transfer", "imitate", "evaluate"):
        run = run_stage(work, stage, params)
        assert run.returncode == 0, f"{stage}: {run.stderr}"
    metrics = json.loads((work / "data/metrics/evaluate.json").read_text())["methods"]
    assert set(metrics) == {"ours", "naive_gail"}
    assert all(r["success_rate"] is None and np.isfinite(r["return_mean"])
               for r in metrics.values())
    assert (work / "data/plots/learning_curves.png").stat().st_size > 5_000
    return metrics


@pytest.mark.parametrize("name", ["walker2d", "halfcheetah"])
def test_experts_demos_and_the_rest_end_to_end(tmp_path, name):
    params = tiny(name, *TINY_REST)
    make_pool(tmp_path, params)
    for source in params["source_names"]:
        expert = tmp_path / "data/models/experts" / source
        assert (expert / "policy.zip").exists() and (expert / "vecnormalize.pkl").exists()
    report = json.loads((tmp_path / "data/metrics/experts.json").read_text())["experts"]
    assert set(report) == set(params["source_names"])
    assert all(np.isfinite(e["return_mean"]) and e["kind"] == "trpo" for e in report.values())
    demos = read_demos(tmp_path / "data/demos/demos.parquet", obs_dim=17)
    assert demos.sim_state is not None and (demos.lengths <= 41).all()
    # the two sources nearest the target are the transferable ones, whole sources at a time
    by_source = {s: bool(demos.transferable[demos.source == s].all())
                 for s in params["source_names"]}
    assert sum(by_source.values()) == 2
    run_rest(tmp_path, params)


def test_hopper_runs_end_to_end_with_x_in_obs(tmp_path):
    params = tiny("hopper", *TINY_REST, "hopper.include_x=true")
    make_pool(tmp_path, params)
    demos = read_demos(tmp_path / "data/demos/demos.parquet", obs_dim=12)
    # obs[:, 0] is the torso's x, which is qpos[0] of the stored simulator state
    np.testing.assert_allclose(demos.obs[:, 0], demos.sim_state[:, 0], atol=1e-5)
    run_rest(tmp_path, params)
    # Hopper scores per trajectory (transfer.score: trajectory): one weight per trajectory
    assert params["transfer"]["score"] == "trajectory"
    w = read_weights(tmp_path / "data/weights/ours.parquet")
    for tid in np.unique(w.traj_id):
        assert np.ptp(w.weight[w.traj_id == tid]) == 0


def test_demos_stage_without_experts_says_which_stage_to_run(tmp_path):
    run = run_stage(tmp_path, "demos", tiny("hopper"))
    assert run.returncode == 2 and "experts" in run.stderr
