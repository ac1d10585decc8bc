"""IQM, probability of improvement and the stratified bootstrap, on hand-computed cases."""

import numpy as np
import pytest
from scipy.stats import mannwhitneyu

from oodil.reporting.statistics import (
    _resample,
    bootstrap_ci,
    improvement_with_ci,
    iqm,
    iqm_with_ci,
    probability_of_improvement,
)


def test_iqm_is_the_mean_of_the_middle_half_of_all_runs_and_tasks():
    scores = np.array([[8.0, 1.0], [2.0, 7.0], [3.0, 6.0], [100.0, 4.0]])  # 1..8 but 5 -> 100
    assert iqm(scores) == pytest.approx((3 + 4 + 6 + 7) / 4)


def test_probability_of_improvement_counts_ties_half_and_averages_tasks():
    x, y = np.array([[1.0], [2.0], [3.0]]), np.array([[2.0], [2.0], [0.0]])
    # x > y in 5 of 9 pairs, equal in 2
    assert probability_of_improvement(x, y) == pytest.approx((5 + 0.5 * 2) / 9)
    u = mannwhitneyu(x[:, 0], y[:, 0], alternative="greater").statistic
    assert probability_of_improvement(x, y) == pytest.approx(u / 9)
    two = probability_of_improvement(np.hstack([x, x + 10]), np.hstack([y, y]))
    assert two == pytest.approx(((6 / 9) + 1.0) / 2)
    assert probability_of_improvement(y, y) == 0.5


def test_the_bootstrap_resamples_runs_within_each_task():
    scores = np.array([[0.0, 10.0], [1.0, 11.0], [2.0, 12.0]])
    res = _resample(scores, 200, np.random.default_rng(0))
    assert res.shape == (200, 3, 2)
    assert set(np.unique(res[:, :, 0])) == {0.0, 1.0, 2.0}
    assert set(np.unique(res[:, :, 1])) == {10.0, 11.0, 12.0}
    # the two tasks draw their runs independently
    assert not np.array_equal(res[:, :, 0], res[:, :, 1] - 10)


def test_intervals_cover_the_estimate_are_seeded_and_shrink_with_runs():
    rng = np.random.default_rng(1)
    few, many = rng.normal(size=(5, 1)), rng.normal(size=(80, 1))
    est, low, high = iqm_with_ci(few, reps=4000, seed=3)
    assert low <= est <= high
    assert (est, low, high) == iqm_with_ci(few, reps=4000, seed=3)
    _, low_m, high_m = iqm_with_ci(many, reps=4000, seed=3)
    assert high_m - low_m < high - low
    assert bootstrap_ci(lambda x: x.mean(axis=(1, 2)), np.full((4, 2), 7.0), reps=100) == (7, 7)


def test_improvement_is_certain_when_every_run_is_better():
    p, low, high = improvement_with_ci(np.array([[5.0], [6.0], [7.0]]),
                                       np.array([[1.0], [2.0]]), reps=2000)
    assert p == low == high == 1.0
    p, low, high = improvement_with_ci(np.array([[1.0], [3.0]]), np.array([[2.0], [2.0]]),
                                       reps=2000)
    assert p == 0.5 and low < 0.5 < high


def test_sampling_diagnostics_measure_where_the_batches_go():
    from conftest import make_table

    from oodil.data import validate_table
    from oodil.data.weights import Weights
    from oodil.reporting.statistics import sampling_diagnostics

    _, demos = validate_table(make_table(lengths=(5, 5, 3)))  # 4, 4, 2 transitions
    demos.transferable = np.array([True, False, True])
    cluster = np.array([0, 0, 1])
    uniform = sampling_diagnostics(demos, Weights.for_demos(demos, np.ones(10), cluster),
                                   np.array(["left", "right", "left"]))
    assert uniform["ess_transitions"] == 10.0
    assert uniform["ess_trajectories"] == round(1 / (0.4 ** 2 + 0.4 ** 2 + 0.2 ** 2), 1)
    assert uniform["mass_second_half"] == 0.5
    assert uniform["mass_by_cluster"] == {"0": 0.8, "1": 0.2}
    assert uniform["mass_by_start"] == {"left": 0.6, "right": 0.4}
    assert uniform["mass_transferable"] == 0.6
    # weights that reach only each path's start starve its second half
    starved = np.array([1, 1, 0, 0, 1, 1, 0, 0, 1, 0], dtype=float)
    s = sampling_diagnostics(demos, Weights.for_demos(demos, starved, cluster))
    assert s["mass_second_half"] == 0.0 and s["ess_transitions"] == 5.0
    assert "mass_by_start" not in s
    one = sampling_diagnostics(demos, Weights.for_demos(demos, np.r_[np.ones(4), np.zeros(6)],
                                                        cluster))
    assert one["ess_trajectories"] == 1.0 and one["mass_transferable"] == 1.0
