"""The MuJoCo target vector env: same streams as single envs, same-step autoreset."""

import numpy as np
import pytest

from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.envs.mujoco_vector import MujocoVectorEnv


def test_env_i_follows_a_single_env_reset_with_seed_plus_i():
    vec = MujocoVectorEnv(3, "hopper", {"gravity": 12.0})
    single = make_mujoco_env("hopper", {"gravity": 12.0})
    obs, _ = vec.reset(seed=7)
    ref, _ = single.reset(seed=9)
    np.testing.assert_allclose(obs[2], ref, rtol=1e-6, atol=1e-6)
    action = np.full((3, 3), 0.3)
    for _ in range(5):
        obs, *_ = vec.step(action)
        ref, *_ = single.step(action[2])
    np.testing.assert_allclose(obs[2], ref, rtol=1e-5, atol=1e-5)


def test_time_limit_autoresets_in_the_same_step_with_the_final_obs():
    vec = MujocoVectorEnv(2, "halfcheetah", {"leg_force": [1.0, 1.0]}, max_episode_steps=4)
    vec.reset(seed=0)
    for _ in range(4):
        obs, _, terminated, truncated, info = vec.step(np.zeros((2, 6)))
    assert truncated.all() and not terminated.any()
    assert info["_final_obs"].all() and info["final_obs"].shape == obs.shape
    assert not np.allclose(info["final_obs"], obs)  # obs is already the next episode's first
    assert (vec.steps == 0).all()


@pytest.mark.parametrize("scenario, dynamics", [("hopper", {"gravity": 12.0}),
                                                ("walker2d", {"foot_friction": 19.9}),
                                                ("halfcheetah", {"leg_force": [1.0, 0.05]}),
                                                ("halfcheetah", {"leg_force": [1.0, 3.0],
                                                                 "max_pitch": 0.3})])
@pytest.mark.parametrize("include_x", [False, True])
def test_every_stream_equals_the_gymnasium_envs_step(scenario, dynamics, include_x):
    """The vectorised step gives the v5 env's obs, reward and termination, bit for bit."""
    n = 3
    vec = MujocoVectorEnv(n, scenario, dynamics, include_x, max_episode_steps=10_000)
    refs = [make_mujoco_env(scenario, dynamics, include_x) for _ in range(n)]
    obs, _ = vec.reset(seed=4)
    for i, ref in enumerate(refs):
        np.testing.assert_array_equal(obs[i], ref.reset(seed=4 + i)[0].astype(np.float32))
    tips = "max_pitch" in dynamics
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(300):
        actions = rng.uniform(-1, 1, (n, *vec.single_action_space.shape)).astype(np.float32)
        obs, reward, terminated, truncated, info = vec.step(actions)
        assert not truncated.any()
        for i, ref in enumerate(refs):
            ref_obs, ref_reward, ref_term, _, _ = ref.step(actions[i])
            assert terminated[i] == ref_term and reward[i] == ref_reward
            if ref_term:
                np.testing.assert_array_equal(info["final_obs"][i], ref_obs.astype(np.float32))
                ref_obs = ref.reset()[0]
                ended += 1
            np.testing.assert_array_equal(obs[i], ref_obs.astype(np.float32))
    # random actions topple the legged robots, and tip a cheetah past 0.3 rad
    assert ended > 0 or (scenario == "halfcheetah" and not tips)
