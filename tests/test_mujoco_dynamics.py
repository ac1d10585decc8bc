"""The paper's MuJoCo dynamics changes are really in the compiled model; reset-to-state works."""

import mujoco
import numpy as np
import pytest

from oodil.envs.mujoco_dynamics import (
    CHEETAH_BACK,
    CHEETAH_FRONT,
    WALKER_FEET,
    make_mujoco_env,
)


def test_hopper_gravity_is_read_back_from_the_model():
    env = make_mujoco_env("hopper", {"gravity": 12.0})
    np.testing.assert_allclose(env.unwrapped.model.opt.gravity, [0.0, 0.0, -12.0])
    stock = make_mujoco_env("hopper", {})
    np.testing.assert_allclose(stock.unwrapped.model.opt.gravity, [0.0, 0.0, -9.81])


def test_walker_foot_friction_is_read_back_from_the_model():
    env = make_mujoco_env("walker2d", {"foot_friction": 19.9})
    model = env.unwrapped.model
    for name in WALKER_FEET:
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
        assert model.geom_friction[g, 0] == pytest.approx(19.9)
    torso = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "torso_geom")
    assert model.geom_friction[torso, 0] == pytest.approx(0.9)  # other geoms untouched


def test_cheetah_leg_gears_are_scaled_per_leg():
    stock = make_mujoco_env("halfcheetah", {}).unwrapped.model
    env = make_mujoco_env("halfcheetah", {"leg_force": [1.0, 0.05]}).unwrapped.model
    for names, factor in ((CHEETAH_FRONT, 1.0), (CHEETAH_BACK, 0.05)):
        for n in names:
            a = mujoco.mj_name2id(env, mujoco.mjtObj.mjOBJ_ACTUATOR, n)
            assert env.actuator_gear[a, 0] == pytest.approx(stock.actuator_gear[a, 0] * factor)


def test_gravity_changes_the_motion():
    def fall(g):
        env = make_mujoco_env("hopper", {"gravity": g})
        env.reset(seed=0)
        for _ in range(20):
            env.step(np.zeros(3))
        return env.sim_state[1]  # height of the torso

    assert fall(15.0) < fall(2.0)


@pytest.mark.parametrize("scenario", ["hopper", "walker2d", "halfcheetah"])
def test_reset_to_state_reproduces_a_stored_next_state(scenario):
    env = make_mujoco_env(scenario, {})
    _, info = env.reset(seed=1)
    rng = np.random.default_rng(0)
    states, obs_next, actions = [info["sim_state"]], [], []
    for _ in range(10):
        a = rng.uniform(-1, 1, env.action_space.shape)
        obs, _, _, _, info = env.step(a)
        actions.append(a)
        obs_next.append(obs)
        states.append(info["sim_state"])
    other = make_mujoco_env(scenario, {})
    for t in (0, 4, 9):
        other.reset(options={"state": states[t]})
        obs, _, _, _, info = other.step(actions[t])
        np.testing.assert_allclose(obs, obs_next[t], atol=1e-9)
        np.testing.assert_allclose(info["sim_state"], states[t + 1], atol=1e-9)


def test_include_x_adds_the_position():
    assert make_mujoco_env("hopper", {}, include_x=True).observation_space.shape == (12,)
    assert make_mujoco_env("hopper", {}).observation_space.shape == (11,)
    with pytest.raises(ValueError, match="unknown MuJoCo scenario"):
        make_mujoco_env("ant", {})
