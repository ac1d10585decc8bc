"""``scenario: gym``: any gymnasium env as the target, an SB3 expert per source, the rest of the
pipeline unchanged; Pendulum's conf through the stages on tiny budgets."""

import json

import numpy as np
import pytest
from conftest import run_stage

from oodil import scenarios
from oodil.config import compose
from oodil.data import read_demos
from oodil.scenarios.gym import GymScenario, algorithm

TINY = ["gym.max_episode_steps=30", "gym.trajectories.g_2=3", "gym.trajectories.g_5=3",
        "gym.trajectories.g_9p5=3", "gym.trajectories.g_10p5=3", "gym.trajectories.g_15=3",
        "experts.eval_episodes=2", "cluster.n_clusters=2", "cluster.sub_length=5",
        "cluster.hidden=16", "cluster.pretrain_iters=5", "cluster.joint_iters=10",
        "cluster.batch_size=8", "transfer.steps=256", "imitate.steps=256",
        "imitate.eval_every=128", "imitate.eval_episodes=2", "imitate.seeds=[0]",
        "evaluate.episodes=2", "gail.n_envs=4", "gail.n_steps=32", "gail.batch_size=64",
        "gail.n_epochs=1", "gail.disc_updates=2", "n_workers=1", "methods=[ours,naive_gail]"]


def test_the_pendulum_conf_builds_a_gym_scenario():
    p = compose(["scenario=pendulum"])
    built = scenarios.build(p)
    assert isinstance(built, GymScenario) and built.obs_dim == 3
    assert {s.name for s in built.sources if s.transferable} == {"g_9p5", "g_10p5"}
    env = built.target_env().make(2)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (2, 3)
    assert dict(built.target.kwargs) == {"g": 10.0}


def test_bad_gym_settings_are_refused_by_name():
    block = compose(["scenario=pendulum"])["gym"]
    with pytest.raises(ValueError, match=r"gym\.sources\.g_2\.colour"):
        GymScenario.from_params({**block, "sources": {**block["sources"], "g_2": {
            **block["sources"]["g_2"], "colour": 1}}})
    with pytest.raises(ValueError, match=r"g_2\.transferable must be true or false"):
        GymScenario.from_params({**block, "sources": {**block["sources"], "g_2": {
            "kwargs": {"g": 2.0}}}})
    with pytest.raises(ValueError, match=r"not an SB3 / sb3-contrib algorithm"):
        algorithm("dreamer")
    assert algorithm("SAC").__name__ == "SAC" and algorithm("trpo").__name__ == "TRPO"


@pytest.mark.slow
def test_pendulum_runs_end_to_end(tmp_path):
    params = compose(["scenario=pendulum", *TINY])
    for source in params["gym"]["sources"].values():  # PPO: a few seconds, not SAC's minutes
        source["expert"] = {"algo": "ppo", "steps": 128, "kwargs": {"n_steps": 64,
                                                                    "batch_size": 32}}
    for source in params["source_names"]:
        run = run_stage(tmp_path, "experts", params, source)
        assert run.returncode == 0, run.stderr
        assert (tmp_path / "data/models/experts" / source / "model.zip").exists()
    for stage in ("demos", "cluster", "transfer", "imitate", "evaluate"):
        run = run_stage(tmp_path, stage, params)
        assert run.returncode == 0, f"{stage}: {run.stderr}"
    demos = read_demos(tmp_path / "data/demos/demos.parquet", obs_dim=3)
    assert demos.n_trajectories == 15 and (demos.lengths == 31).all()
    assert demos.sim_state is None and demos.transferable.sum() == 6
    metrics = json.loads((tmp_path / "data/metrics/evaluate.json").read_text())
    assert metrics["scenario"] == "gym" and set(metrics["methods"]) == {"ours", "naive_gail"}
    assert all(np.isfinite(r["return_mean"]) for r in metrics["methods"].values())
    # reset-to-state baselines need a state setter a generic env does not declare
    run = run_stage(tmp_path, "transfer", {**params, "methods": ["id_random"]})
    assert run.returncode == 2 and "sim_state" in run.stderr
