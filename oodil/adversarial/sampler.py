"""Demonstration batches drawn with per-transition probabilities p_w ∝ w (paper Eq. 7)."""

from __future__ import annotations

import numpy as np


class WeightedTransitionSampler:
    """Samples indices of demonstration transitions with probability proportional to weight.

    Inverse-CDF sampling on a precomputed cumulative sum: O(batch · log n) per batch, exact
    for any non-negative weights (zero-weight transitions are never drawn).
    """

    def __init__(self, weights: np.ndarray, rng: np.random.Generator) -> None:
        w = np.asarray(weights, dtype=np.float64)
        if w.ndim != 1 or len(w) == 0:
            raise ValueError("need a non-empty 1-D array of weights")
        if not np.isfinite(w).all() or (w < 0).any():
            raise ValueError("weights must be finite and >= 0")
        total = w.sum()
        if total <= 0:
            raise ValueError("all weights are zero: no demonstration would ever be sampled")
        self.probabilities = w / total
        self._cdf = np.cumsum(self.probabilities)
        self._cdf[-1] = 1.0
        self._rng = rng

    def sample(self, batch: int) -> np.ndarray:
        u = self._rng.random(batch)
        return np.searchsorted(self._cdf, u, side="right").clip(0, len(self._cdf) - 1)
