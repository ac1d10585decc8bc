"""The ground-truth transferable flag on hand-made paths."""

import numpy as np

from oodil.envs import driving_world as world
from oodil.envs.driving_world import DrivingDynamics, path_is_transferable
from oodil.scenarios.driving import DrivingSource, generate_source

TARGET = DrivingDynamics((0.4, 0.25), 1.0)  # obstacles x in [0, 24] and [37.5, 52.5]


def straight(x: float, speed: float, y_end: float = 43.0) -> np.ndarray:
    y = np.arange(5.0, y_end, speed * world.DT)
    return np.stack([np.full_like(y, x), y], axis=1)


def test_clear_path_at_target_speed_is_transferable():
    assert path_is_transferable(straight(30.0, 1.0), TARGET)  # middle gap
    assert path_is_transferable(straight(56.0, 1.0), TARGET)  # right gap


def test_path_through_an_obstacle_is_not():
    assert not path_is_transferable(straight(10.0, 1.0), TARGET)
    assert not path_is_transferable(straight(45.0, 1.0), TARGET)


def test_path_at_another_speed_is_not():
    assert not path_is_transferable(straight(30.0, 5.0), TARGET)


def test_path_short_of_the_goal_is_not():
    assert not path_is_transferable(straight(30.0, 1.0, y_end=40.0), TARGET)


def test_a_segment_cutting_an_obstacle_corner_is_caught():
    # Both points lie outside obstacle 1 (x <= 24); the segment between them crosses its corner.
    xy = np.array([[24.05, 22.45], [23.95, 22.55]])
    assert world.segments_hit_rectangles(xy[:1], xy[1:], TARGET.obstacles()).all()
    # A leg of the step just outside touches nothing.
    xy2 = np.array([[24.2, 22.45], [24.2, 22.55]])
    assert not world.segments_hit_rectangles(xy2[:1], xy2[1:], TARGET.obstacles()).any()


def test_path_leaving_the_world_is_not():
    path = straight(30.0, 1.0)
    path[100:, 0] = 61.0
    assert not path_is_transferable(path, TARGET)


def test_rule_demonstrators_succeed_and_flags_follow_the_geometry():
    rng = np.random.default_rng(0)
    target_demos = generate_source(DrivingSource("target", TARGET, 3000), TARGET, rng)
    assert target_demos.transferable.all()
    fast = generate_source(DrivingSource("fast", DrivingDynamics((0.25, 0.25), 5.0), 1000),
                           TARGET, rng)
    assert not fast.transferable.any()
    for demos in (target_demos, fast):
        assert np.isnan(demos.reward[demos.offsets[1:] - 1]).all()  # no reward after last state
        last = demos.offsets[1:] - 2
        assert (demos.reward[last] > world.GOAL_REWARD / 2).all()  # every kept demo succeeded


def test_generation_is_deterministic():
    src = DrivingSource("s", DrivingDynamics((0.1, 0.5), 1.0), 2000)
    a = generate_source(src, TARGET, np.random.default_rng(7))
    b = generate_source(src, TARGET, np.random.default_rng(7))
    np.testing.assert_array_equal(a.obs, b.obs)
    np.testing.assert_array_equal(a.transferable, b.transferable)
