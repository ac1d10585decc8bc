"""Replay from sim_state (oodil.envs.replay): the target reproduces what weaker legs do and cannot
reproduce what stronger legs do; the physical HalfCheetah variant states labels that agree."""

import numpy as np

from oodil import scenarios
from oodil.config.compose import compose
from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.envs.replay import best_command, tracking_errors


def source_transitions(leg_force, steps=15, seed=0):
    env = make_mujoco_env("halfcheetah", {"leg_force": leg_force})
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    states, s, s_next, commands = [], [], [], []
    for _ in range(steps):
        u = rng.uniform(-1.0, 1.0, env.action_space.shape)
        states.append(info["sim_state"])
        s.append(obs)
        commands.append(u)
        obs, *_, info = env.step(u)
        s_next.append(obs)
    return tuple(map(np.asarray, (states, s, s_next, commands)))


def test_weaker_legs_are_replayed_and_stronger_legs_are_not():
    target = make_mujoco_env("halfcheetah", {"leg_force": [1.0, 1.0]})
    weak = tracking_errors(target, *source_transitions([1.0, 0.5])[:3])
    strong = tracking_errors(target, *source_transitions([3.0, 3.0])[:3])
    assert np.median(weak) < 1e-3
    assert np.median(strong) > 0.1
    assert (np.sort(strong)[len(strong) // 4:] > np.sort(weak)[len(weak) // 4:]).all()


def test_the_best_command_of_a_weaker_source_is_its_command_scaled():
    states, _, s_next, commands = source_transitions([1.0, 0.5], steps=3)
    target = make_mujoco_env("halfcheetah", {"leg_force": [1.0, 1.0]})
    scale = np.array([0.5, 0.5, 0.5, 1.0, 1.0, 1.0])  # back leg (actuators 0-2) at half force
    u, reached = best_command(target, states[2], s_next[2])
    assert np.abs(reached - s_next[2]).max() < 1e-4
    assert np.allclose(u, commands[2] * scale, atol=0.02)


def test_the_physical_variant_states_its_labels_and_is_reported_apart():
    params = compose(["scenario=halfcheetah_feasible"])
    scenario = scenarios.build(params)
    labels = {s.name: s.transferable for s in scenario.sources}
    assert labels == {"leg_force_1_0p9": True, "leg_force_0p9_1": True,
                      "leg_force_1_3": False, "leg_force_3_1": False}
    assert scenarios.label(params) == "halfcheetah/feasible"
    assert scenarios.label(compose(["scenario=halfcheetah"])) == "halfcheetah"
