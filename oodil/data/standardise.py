"""Per-dimension standardisation statistics, shared by every network that standardises its input."""

from __future__ import annotations

import numpy as np

MIN_STD = 1e-6  # a dimension whose std is below this is (nearly) constant: it is divided by 1


def safe_std(x: np.ndarray) -> np.ndarray:
    """Per-dimension std over rows, 1 where a dimension is (nearly) constant."""
    std = x.std(axis=0)
    std[std < MIN_STD] = 1.0
    return std


def mean_and_std(x: np.ndarray, weights: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(mean, safe_std) over rows, in the dtype of ``x``; with ``weights`` (one per row, not
    all 0), of the rows as drawn ∝ weight, so a row of weight 0 counts for nothing."""
    if weights is None:
        return x.mean(axis=0), safe_std(x)
    w = np.asarray(weights, dtype=np.float64)
    if not w.sum() > 0:
        raise ValueError("standardising by weight: every row weighs 0")
    mean = np.average(x, axis=0, weights=w)
    std = np.sqrt(np.average((x - mean) ** 2, axis=0, weights=w))
    std[std < MIN_STD] = 1.0
    return mean.astype(x.dtype), std.astype(x.dtype)


def counted_by(rule: str, weights: np.ndarray | None) -> np.ndarray | None:
    """The weights a network's input statistics count demonstration rows by under ``rule``
    (``standardise_by``): all: None, every row alike; weighted: the sampling weights."""
    if rule == "all" or weights is None:
        return None
    return np.asarray(weights, dtype=np.float64)
