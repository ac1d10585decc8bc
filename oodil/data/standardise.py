"""Per-dimension standardisation statistics, shared by every network that standardises its input."""

from __future__ import annotations

import numpy as np

MIN_STD = 1e-6  # a dimension whose std is below this is (nearly) constant: it is divided by 1


def safe_std(x: np.ndarray) -> np.ndarray:
    """Per-dimension std over rows, 1 where a dimension is (nearly) constant."""
    std = x.std(axis=0)
    std[std < MIN_STD] = 1.0
    return std


def mean_and_std(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mean, safe_std) over rows, in the dtype of ``x``."""
    return x.mean(axis=0), safe_std(x)
