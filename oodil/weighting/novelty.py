"""How unlike the pool a new trajectory's transitions are: a calibrated out-of-distribution score.

A transition is the pair (s, s' − s), each part standardised by the pool's statistics; its
novelty is the distance to the nearest pool transition (a fixed random subset of at most
``max_reference`` of them). A trajectory's novelty is the median over its transitions. The
threshold is the ``quantile`` of the pool's own trajectories scored out of fold (two halves by
trajectory, each against the other's reference), so about 1 − ``quantile`` of new samples of the
pool's own sources exceed it. A trajectory beyond it shows transitions no source of the pool
made: its discriminator weight is an extrapolation. No label is read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from oodil.data.demos import Demonstrations

MAX_REFERENCE = 30_000
QUANTILE = 0.99
QUERY_CHUNK = 65_536  # transitions per nearest-neighbour query: memory bounded for any pool


def transition_features(demos: Demonstrations) -> tuple[np.ndarray, np.ndarray]:
    """(s, s' − s) per transition and its trajectory index."""
    rows, traj = demos.transition_index()
    s, s_next = demos.transitions(rows)
    return np.concatenate([s, s_next - s], axis=1).astype(np.float64), traj


def median_per_trajectory(values: np.ndarray, traj: np.ndarray, n: int) -> np.ndarray:
    """The median of ``values`` over each trajectory's transitions (``traj`` sorted)."""
    bounds = np.searchsorted(traj, np.arange(n + 1))
    return np.array([np.median(values[bounds[i]:bounds[i + 1]]) for i in range(n)])


@dataclass
class NoveltyModel:
    """The pool's standardised transitions (a subset) and the out-of-fold threshold."""

    mean: np.ndarray
    std: np.ndarray
    reference: np.ndarray  # (m, 2 * obs_dim) standardised pool transitions
    threshold: float

    @classmethod
    def fit(cls, pool: Demonstrations, seed: int = 0, max_reference: int = MAX_REFERENCE,
            quantile: float = QUANTILE) -> NoveltyModel:
        if not 0 < quantile < 1:
            raise ValueError(f"novelty quantile must be in (0, 1), got {quantile}")
        if pool.n_trajectories < 4:
            raise ValueError("the novelty score needs a pool of at least 4 trajectories")
        feats, traj = transition_features(pool)
        mean, std = feats.mean(axis=0), feats.std(axis=0) + 1e-8
        feats = (feats - mean) / std
        rng = np.random.default_rng(seed)
        keep = np.zeros(len(feats), dtype=bool)
        keep[rng.choice(len(feats), min(len(feats), max_reference), replace=False)] = True
        half = rng.permutation(pool.n_trajectories) % 2  # two folds by trajectory
        out_of_fold = np.zeros(pool.n_trajectories)
        for fold in (0, 1):
            ref = keep & (half[traj] != fold)
            query = half[traj] == fold
            dist = _nearest(feats[ref], feats[query])
            members = np.flatnonzero(half == fold)
            local = np.searchsorted(members, traj[query])
            out_of_fold[members] = median_per_trajectory(dist, local, len(members))
        return cls(mean, std, feats[keep].astype(np.float32),
                   float(np.quantile(out_of_fold, quantile)))

    def score(self, demos: Demonstrations) -> np.ndarray:
        """Each trajectory's novelty (median distance of its transitions to the pool's)."""
        feats, traj = transition_features(demos)
        if feats.shape[1] != self.reference.shape[1]:
            raise ValueError(f"the novelty model expects obs_dim {self.reference.shape[1] // 2}, "
                             f"the demonstrations have {demos.obs_dim}")
        dist = _nearest(self.reference, (feats - self.mean) / self.std)
        return median_per_trajectory(dist, traj, demos.n_trajectories)


def _nearest(reference: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Euclidean distance of each query row to its nearest reference row: an exact k-d tree
    search (scipy's; sliding-midpoint splits, which build and search fastest on these
    trajectory-shaped sets: docs/benchmarks.md), in chunks of ``QUERY_CHUNK`` rows, on every
    core (each row's answer is exact, so the same on any number)."""
    tree = cKDTree(np.asarray(reference, dtype=np.float64), leafsize=32, balanced_tree=False)
    out = np.empty(len(query))
    for start in range(0, len(query), QUERY_CHUNK):
        out[start:start + QUERY_CHUNK], _ = tree.query(query[start:start + QUERY_CHUNK], k=1,
                                                       workers=-1)
    return out
