"""The Panda push env: disabled joints, action space, reset-to-state, the paper's reward."""

import numpy as np
import pytest

from oodil.envs.panda import ARM_JOINTS, GOAL_X, HOME_HAND, PandaPushEnv, enabled_joints
from oodil.scenarios.panda import ScriptedPush


@pytest.fixture(scope="module")
def env():
    e = PandaPushEnv(disabled=(1, 3))
    yield e
    e.close()


def test_one_action_dimension_per_enabled_joint():
    for disabled in [(), (1,), (1, 3), (1, 3, 4, 6)]:
        e = PandaPushEnv(disabled=disabled)
        assert e.action_space.shape == (ARM_JOINTS - len(disabled),)
        assert e.enabled == enabled_joints(disabled)
        e.close()
    with pytest.raises(ValueError, match=r"numbered 1\.\.7"):
        enabled_joints((0,))


def test_a_disabled_joint_does_not_move_under_any_action(env):
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    start = env.sim_state[:ARM_JOINTS].copy()
    for _ in range(40):
        _, _, ended, _, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        if ended:
            env.reset(seed=1)
            start = env.sim_state[:ARM_JOINTS].copy()
        q = env.sim_state[:ARM_JOINTS]
        np.testing.assert_allclose(q[[0, 2]], start[[0, 2]], atol=1e-9)


def test_reset_to_a_stored_state_reproduces_the_next_state(env):
    rng = np.random.default_rng(1)
    env.reset(seed=2)
    for _ in range(5):
        env.step(rng.uniform(-1, 1, env.action_space.shape))
    state = env.sim_state.copy()
    action = rng.uniform(-1, 1, env.action_space.shape)
    first, *_ = env.step(action)
    env.reset(seed=3)
    env.reset(options={"state": state})
    np.testing.assert_allclose(env.sim_state, state, atol=1e-9)
    again, *_ = env.step(action)
    np.testing.assert_allclose(again, first, atol=1e-6)


def test_the_reward_of_a_scripted_success_and_of_a_failure(env):
    push = ScriptedPush()
    env.reset(seed=0)
    push.reset()
    total, ended, info = 0.0, False, {}
    while not ended:
        _, r, ended, cut, info = env.step(push(env))
        total += r
        ended = ended or cut
    assert info["success"] and env.box_position()[0] >= GOAL_X
    assert total == pytest.approx(1000 + 100 * (env.box_position()[0] - 0.5), abs=1.0)

    env.reset(seed=0)  # pass the box: drive the hand forward over it
    state = env.sim_state.copy()
    state[2 * ARM_JOINTS:2 * ARM_JOINTS + 3] = [0.3, 0.3, 0.025]  # box out of the way, behind
    env.reset(options={"state": state})
    _, r, ended, _, info = env.step(np.zeros(env.action_space.shape))
    assert ended and not info["success"] and r == pytest.approx(-1000, abs=1.0)


def test_a_joint_held_off_home_stays_there_and_the_hand_starts_at_the_usual_point():
    e = PandaPushEnv(disabled=(4,), held={4: -1.6})
    e.reset(seed=0)
    np.testing.assert_allclose(e.sim_state[3], -1.6, atol=1e-9)
    np.testing.assert_allclose(e.ee_position(), HOME_HAND, atol=0.02)  # start noise only
    rng = np.random.default_rng(0)
    for _ in range(20):
        e.step(rng.uniform(-1, 1, e.action_space.shape))
    np.testing.assert_allclose(e.sim_state[3], -1.6, atol=1e-9)
    e.close()
    with pytest.raises(ValueError, match="held angles are for disabled joints only"):
        PandaPushEnv(disabled=(1,), held={4: -1.6})
