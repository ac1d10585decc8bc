"""The novelty score: calibrated on the pool out of fold, it flags transitions no source made
and leaves new samples of the pool's own sources alone."""

import numpy as np
import pytest

from oodil.data import Demonstrations
from oodil.weighting.novelty import NoveltyModel, median_per_trajectory


def walks(n: int, speed: float, seed: int, length: int = 30) -> Demonstrations:
    """Velocities (vx, vy) of constant-speed runs on slowly turning headings: the source's
    'dynamics' is its speed."""
    rng = np.random.default_rng(seed)
    heading = rng.uniform(0, 2 * np.pi, (n, 1)) + 0.05 * np.arange(length)
    obs = speed * np.stack([np.cos(heading), np.sin(heading)], axis=-1)
    return Demonstrations(traj_id=np.arange(n), offsets=np.arange(n + 1) * length,
                          obs=obs.reshape(n * length, 2).astype(np.float32),
                          source=np.full(n, f"speed_{speed}", dtype=object))


def test_unseen_dynamics_are_flagged_and_the_pools_own_are_not():
    pool = Demonstrations.concatenate([walks(100, 0.1, 0), walks(100, 1.0, 1)])
    pool.traj_id = np.arange(pool.n_trajectories)
    model = NoveltyModel.fit(pool, seed=0)
    own = Demonstrations.concatenate([walks(100, 0.1, 10), walks(100, 1.0, 11)])
    assert (model.score(own) > model.threshold).mean() <= 0.05
    between = walks(50, 0.4, 12)  # a speed no source drives
    assert (model.score(between) > model.threshold).mean() >= 0.9


def test_the_threshold_is_out_of_fold_and_the_score_is_a_median():
    pool = walks(60, 1.0, 0)
    model = NoveltyModel.fit(pool, seed=0)
    # in fold, every pool transition is its own nearest neighbour: distance 0
    assert model.threshold > 0 and np.allclose(model.score(pool), 0, atol=1e-5)
    traj = np.array([0, 0, 0, 1, 1])
    np.testing.assert_allclose(median_per_trajectory(np.array([1., 5., 2., 7., 9.]), traj, 2),
                               [2.0, 8.0])
    with pytest.raises(ValueError, match="obs_dim"):
        model.score(Demonstrations(np.arange(1), np.array([0, 2]), np.zeros((2, 3), np.float32),
                                np.array(['x'], dtype=object)))
