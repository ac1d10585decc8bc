import gymnasium as gym
import numpy as np
import pytest

from oodil.envs import DRIVING_ID, DrivingEnv, DrivingVectorEnv
from oodil.envs import driving_world as world


@pytest.mark.parametrize("speed", [1.0, 5.0])
def test_straight_drive_moves_speed_times_dt(speed):
    env = DrivingEnv(speed=speed)
    env.reset(options={"state": (30.0, 5.0, np.pi / 2)})
    for k in range(1, 11):
        obs, reward, term, trunc, info = env.step(np.zeros(1))
        x, y, heading = info["sim_state"]
        assert x == pytest.approx(30.0)
        assert y == pytest.approx(5.0 + k * speed * world.DT)
        assert heading == pytest.approx(np.pi / 2)
        assert reward == world.STEP_REWARD and not term and not trunc
        assert obs[3] == pytest.approx(speed) and obs[2] == pytest.approx(0.0, abs=1e-6)


def test_collision_ends_with_crash_reward():
    env = DrivingEnv(obstacles=(0.4, 0.25))
    env.reset(options={"state": (10.0, 22.45, np.pi / 2)})  # just below obstacle 1
    _, reward, term, trunc, info = env.step(np.zeros(1))
    assert term and not trunc and not info["success"]
    assert reward == world.STEP_REWARD + world.CRASH_REWARD


def test_leaving_the_world_ends_with_crash_reward():
    env = DrivingEnv()
    env.reset(options={"state": (0.05, 10.0, np.pi)})
    _, reward, term, _, info = env.step(np.zeros(1))
    assert term and reward == world.STEP_REWARD + world.CRASH_REWARD and not info["success"]


def test_goal_ends_with_goal_reward():
    env = DrivingEnv()
    env.reset(options={"state": (30.0, world.GOAL_Y - 0.05, np.pi / 2)})
    _, reward, term, _, info = env.step(np.zeros(1))
    assert term and info["success"]
    assert reward == world.STEP_REWARD + world.GOAL_REWARD


def test_truncation_at_max_steps():
    env = DrivingEnv(max_episode_steps=5)
    env.reset(options={"state": (30.0, 5.0, np.pi / 2)})
    flags = [env.step(np.zeros(1))[3] for _ in range(5)]
    assert flags == [False] * 4 + [True]


def test_steering_turns_left_for_positive_action():
    env = DrivingEnv()
    env.reset(options={"state": (30.0, 5.0, np.pi / 2)})
    obs, *_ = env.step(np.ones(1))
    assert obs[5] > 0  # yaw rate
    assert env.sim_state[2] > np.pi / 2


def test_vector_env_equals_single_envs_step_for_step():
    n, seed = 6, 123
    venv = DrivingVectorEnv(n, max_episode_steps=60)
    singles = [DrivingEnv(max_episode_steps=60) for _ in range(n)]
    vobs, _ = venv.reset(seed=seed)
    sobs = np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(singles)])
    np.testing.assert_array_equal(vobs, sobs)
    rng = np.random.default_rng(0)
    resets = 0
    for _ in range(400):
        actions = rng.uniform(-1, 1, size=(n, 1)).astype(np.float32)
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(actions)
        for i, env in enumerate(singles):
            obs, rew, term, trunc, info = env.step(actions[i])
            assert rew == vrew[i] and term == vterm[i] and trunc == vtrunc[i]
            if term or trunc:
                resets += 1
                assert vinfo["_final_obs"][i]
                np.testing.assert_array_equal(vinfo["final_obs"][i], obs)
                assert vinfo["success"][i] == info["success"]
                obs, _ = env.reset()
            np.testing.assert_array_equal(vobs[i], obs)
    assert resets > n  # autoreset was exercised


def test_registered_and_vectorised_through_gymnasium():
    env = gym.make(DRIVING_ID, obstacles=(0.5, 0.25), speed=5.0)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (world.OBS_DIM,) and env.observation_space.contains(obs)
    venv = gym.make_vec(DRIVING_ID, num_envs=4, vectorization_mode="vector_entry_point")
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (4, world.OBS_DIM)
    assert venv.action_space.shape == (4, 1)


def test_render_gives_rgb_array():
    env = DrivingEnv(render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(20):
        env.step(np.zeros(1))
    img = env.render()
    assert img.dtype == np.uint8 and img.shape == (250, 300, 3)
    assert (img == (90, 90, 90)).all(axis=-1).any()  # obstacles drawn
    assert (img == (220, 40, 40)).all(axis=-1).any()  # car drawn


def test_reset_to_state_rejects_wrong_shape():
    with pytest.raises(ValueError, match="x, y, heading"):
        DrivingEnv().reset(options={"state": (1.0, 2.0)})


def test_obs_to_xy_inverts_normalisation():
    state = np.array([[12.0, 33.0, 1.0]])
    obs = world.observe(state, world.rest_kinematics(state, 1.0))
    np.testing.assert_allclose(world.obs_to_xy(obs)[0], [12.0, 33.0], rtol=1e-6)
