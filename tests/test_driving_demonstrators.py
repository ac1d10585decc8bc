"""Driving's rule demonstrators: the paper's heading rule, pure pursuit, per-source settings."""

import math

import numpy as np
import pytest

from oodil.envs import driving_world as world
from oodil.envs.driving_world import DrivingDynamics
from oodil.scenarios.driving import (
    Demonstrator,
    DrivingScenario,
    DrivingSource,
    generate_source,
    rollout_rule,
)

TARGET = DrivingDynamics((0.4, 0.25), 1.0)


def test_the_heading_rule_steers_gain_times_the_heading_error():
    state = np.array([[10.0, 5.0, math.pi / 2]])  # heading straight up
    target = np.array([[20.0, 15.0]])  # 45 degrees to the right: error -pi/4
    cmd = Demonstrator("heading", gain=1.5).steering(state, target)
    assert cmd == pytest.approx([1.5 * -math.pi / 4])


def test_pure_pursuit_steers_the_bicycle_angle_through_the_look_ahead_point():
    state = np.array([[10.0, 5.0, math.pi / 2], [10.0, 5.0, math.pi / 2]])
    near, far = np.array([10.0 + 3.0, 5.0 + 3.0]), np.array([10.0 + 30.0, 5.0 + 30.0])
    cmd = Demonstrator("pursuit", gain=1.0).steering(state, np.stack([near, far]))
    wheelbase = world.LR + world.LF
    # error -pi/4 for both; look-ahead = the distance, clipped to [2, 10]
    expected = [math.atan(2 * wheelbase * math.sin(-math.pi / 4) / math.hypot(3, 3)),
                math.atan(2 * wheelbase * math.sin(-math.pi / 4) / 10.0)]
    assert cmd == pytest.approx(np.array(expected) / world.MAX_STEER)
    on_course = Demonstrator("pursuit").steering(state[:1], np.array([[10.0, 25.0]]))
    assert on_course == pytest.approx([0.0])


def test_each_controller_drives_its_own_dynamics_to_the_goal_on_other_paths():
    dyn = DrivingDynamics((0.1, 0.5), 1.0)
    runs = {c: rollout_rule(dyn, 64, np.random.default_rng(0), demonstrator=Demonstrator(c))
            for c in ("heading", "pursuit")}
    for *_, success in runs.values():
        assert success.mean() >= 0.9
    heading, pursuit = runs["heading"][0], runs["pursuit"][0]
    steps = min(len(heading), len(pursuit))
    assert not np.allclose(heading[:steps], pursuit[:steps])


def test_a_source_reads_its_controller_and_noise_and_refuses_unknown_settings():
    block = {"target": {"obstacles": [0.4, 0.25], "speed": 1.0},
             "sources": {"s": {"obstacles": [0.1, 0.5], "speed": 1.0, "steps": 100,
                               "controller": "pursuit", "noise": 0.0}}}
    source = DrivingScenario.from_params(block).sources[0]
    assert source.demonstrator == Demonstrator("pursuit", noise=0.0)
    block["sources"]["s"]["contoller"] = "pursuit"
    with pytest.raises(ValueError, match=r"driving.sources.s: unknown setting.*contoller"):
        DrivingScenario.from_params(block)
    with pytest.raises(ValueError, match="controller must be one of"):
        Demonstrator("bang-bang")


def test_noise_free_demonstrations_follow_the_source_demonstrator():
    dyn = DrivingDynamics((0.5, 0.25), 1.0)
    quiet = Demonstrator(noise=0.0)
    a = generate_source(DrivingSource("a", dyn, 500, quiet), TARGET, np.random.default_rng(1))
    b = generate_source(DrivingSource("b", dyn, 500), TARGET, np.random.default_rng(1))
    # the same crossing points and starts; only the steering noise differs
    assert not np.allclose(a.obs[:50], b.obs[:50])
    first = a.obs[a.offsets[0]:a.offsets[1]]
    assert np.abs(np.diff(first[:, 5])).max() < np.abs(
        np.diff(b.obs[b.offsets[0]:b.offsets[1]][:, 5])).max()


def test_the_mixed_pool_has_a_source_that_splits_its_own_paths():
    from oodil.config.compose import compose
    from oodil.scenarios import build

    params = compose(["driving_pool=mixed", "demos.fraction=0.004"])
    scenario = build(params)
    pursuit = [s for s in scenario.sources if s.demonstrator.controller == "pursuit"]
    assert [s.name for s in pursuit] == ["obstacles_0p1_0p5_speed_1"]
    demos, _ = scenario.generate(seed=3)
    own = demos.source == pursuit[0].name
    assert 0.05 < demos.transferable[own].mean() < 0.5
    assert compose(["driving_pool=paper"])["driving"]["sources"] != params["driving"]["sources"]
