"""The MuJoCo target vector env: same streams as single envs, same-step autoreset."""

import numpy as np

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
