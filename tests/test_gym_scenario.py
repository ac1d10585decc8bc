"""``scenario: gym``: any gymnasium env as the target, an SB3 expert per source, the rest of the
pipeline unchanged; Pendulum's conf through the stages on tiny budgets."""

import json

import gymnasium
import numpy as np
import pytest
from conftest import run_stage

from oodil import scenarios
from oodil.config.compose import compose
from oodil.data import read_demos
from oodil.scenarios.gym import GymScenario, algorithm

TINY = ["gym.max_episode_steps=30", "gym.trajectories.g_2=3", "gym.trajectories.g_5=3",
        "gym.trajectories.g_9p5=3", "gym.trajectories.g_10p5=3", "gym.trajectories.g_15=3",
        "experts.eval_episodes=2", "cluster.n_clusters=2", "cluster.sub_length=5",
        "cluster.hidden=16", "cluster.pretrain_iters=5", "cluster.joint_iters=10",
        "cluster.batch_size=8", "transfer.steps=256", "imitate.steps=256",
        "imitate.eval_every=128", "imitate.eval_episodes=2", "imitate.seeds=[0]",
        "evaluate.episodes=2", "gail.n_envs=4", "gail.n_steps=32", "gail.batch_size=64",
        "gail.n_epochs=1", "gail.disc_updates=2", "n_workers=1", "methods=[ours,naive_gail]",
        "baselines.fmdp_steps=256", "baselines.id_rollout_steps=256", "baselines.id_n_envs=4",
        "baselines.id_calibration_steps=128", "baselines.id_epochs=1"]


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


def test_envs_that_cannot_be_made_or_do_not_fit_are_refused_by_name():
    block = compose(["scenario=pendulum"])["gym"]

    def build(target=None, **source):
        g_2 = {**block["sources"]["g_2"], **source}
        return GymScenario.from_params({**block, "target": target or block["target"],
                                        "sources": {**block["sources"], "g_2": g_2}})

    with pytest.raises(ValueError, match=r"gym\.target: cannot make Nope-v9.*doesn't exist"):
        build(target={"id": "Nope-v9"})
    with pytest.raises(ValueError, match=r"gym\.target: cannot make Pendulum-v1.*'colour'"):
        build(target={"id": "Pendulum-v1", "kwargs": {"colour": 1}})
    with pytest.raises(ValueError, match=r"gym\.sources\.g_2: cannot make.*'bogus'"):
        build(kwargs={"g": 2.0, "bogus": 1})
    with pytest.raises(ValueError, match=r"gym\.sources\.g_2: CartPole-v1's observations "
                                         r"are .*not of the target's shape \(3,\)"):
        build(id="CartPole-v1", kwargs={})
    with pytest.raises(ValueError, match=r"gym\.target: FrozenLake-v1's observations are "
                                         r"Discrete.*flat Box"):
        build(target={"id": "FrozenLake-v1"})


class FixedRule:
    """A deterministic stand-in for a trained expert."""

    def predict(self, obs, deterministic=True):
        return np.array([2.0 * np.sin(3.0 * obs[0])], dtype=np.float32), None


class NoStateSetter(gymnasium.Env):
    observation_space = gymnasium.spaces.Box(-1.0, 1.0, (3,), np.float32)
    action_space = gymnasium.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(3, np.float32), {}

    def step(self, action):
        return np.zeros(3, np.float32), 0.0, False, False, {}


def test_the_pool_records_sim_state_and_the_target_replays_from_it():
    block = compose(["scenario=pendulum"])["gym"]
    same = {"kwargs": {"g": 10.0}, "transferable": True}  # the target's own dynamics
    built = GymScenario.from_params({**block, "sources": {"same": same},
                                     "trajectories": {"same": 2}, "max_episode_steps": 20})
    assert built.sim_state_dim == 2  # Pendulum: (theta, theta dot)
    demos, _, _ = built._rollouts(built.sources[0], FixedRule(), 2, 5, 0)
    assert demos.sim_state.shape == (demos.obs.shape[0], 2)
    env = built.target_env().make(2)
    env.reset(seed=0)
    starts = demos.offsets[:-1]
    np.testing.assert_allclose(env.reset_to(np.arange(2), demos.sim_state[starts]),
                               demos.obs[starts], atol=1e-6)
    for t in range(5):  # the same actions from the same state: the same states
        obs, *_ = env.step(demos.action[starts + t])
        np.testing.assert_allclose(obs, demos.obs[starts + t + 1], atol=1e-5)
        np.testing.assert_allclose(env.sim_states(), demos.sim_state[starts + t + 1], atol=1e-6)


def test_a_source_without_a_state_setter_leaves_the_pool_without_sim_state():
    gymnasium.register("oodil-test/NoStateSetter-v0", entry_point=NoStateSetter)
    try:
        block = compose(["scenario=pendulum"])["gym"]
        built = GymScenario.from_params({
            **block, "sources": {**block["sources"], "g_2": {
                "id": "oodil-test/NoStateSetter-v0", "transferable": False}}})
        assert built.sim_state_dim is None
        demos, _, _ = built._rollouts(built.source("g_9p5"), FixedRule(), 1, 0, 0)
        assert demos.sim_state is None  # so fmdp and id_* are refused by name
    finally:
        gymnasium.registry.pop("oodil-test/NoStateSetter-v0")


@pytest.mark.slow
def test_an_env_that_cannot_be_made_stops_the_experts_stage_before_it_writes(tmp_path):
    params = compose(["scenario=pendulum", "gym.target.id=Nope-v9"])
    run = run_stage(tmp_path, "experts", params, "g_2")
    assert run.returncode == 2
    assert "gym.target: cannot make Nope-v9" in run.stderr and "Traceback" not in run.stderr
    assert not (tmp_path / "data").exists()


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
    assert demos.sim_state.shape == (15 * 31, 2) and demos.transferable.sum() == 6
    metrics = json.loads((tmp_path / "data/metrics/evaluate.json").read_text())
    assert metrics["scenario"] == "gym" and set(metrics["methods"]) == {"ours", "naive_gail"}
    assert all(np.isfinite(r["return_mean"]) for r in metrics["methods"].values())
    # Pendulum has a state setter (unwrapped.state): the reset-to-state baselines run
    run = run_stage(tmp_path, "transfer", {**params, "methods": ["fmdp", "id_random"]})
    assert run.returncode == 0, run.stderr
    for method in ("fmdp", "id_random"):
        assert (tmp_path / "data/weights" / f"{method}.parquet").exists()


def test_a_source_algorithm_that_fails_leaves_its_env_closed(tmp_path, monkeypatch):
    """The expert's training env is closed however its training ends."""
    from oodil.config.settings import ExpertConfig
    from oodil.scenarios import gym

    closed = []

    class Fails:
        def __init__(self, policy, env, **kwargs):
            close = env.close
            env.close = lambda: (close(), closed.append(env))

        def set_logger(self, logger):
            pass

        def learn(self, total_timesteps):
            raise RuntimeError("an algorithm that fails")

    monkeypatch.setattr(gym, "algorithm", lambda name: Fails)
    built = scenarios.build(compose(["scenario=pendulum"]))
    with pytest.raises(RuntimeError, match="an algorithm that fails"):
        built.train_demonstrator("g_2", ExpertConfig(), seed=0, out=tmp_path)
    assert len(closed) == 1
