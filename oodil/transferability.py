"""From a discriminator's D to a transferability weight: per transition (Eq. 6), or per
trajectory (``transfer.score: trajectory``), the geometric mean of its transitions' D.

The paper calls D "the likelihood for a demonstration trajectory to be reproduced", and a
trajectory is reproducible only if all its transitions are, so its score is the
length-normalised product of its D's, given to each of its transitions.
"""

from __future__ import annotations

import numpy as np

from oodil.data.weights import runs

_FLOOR = 1e-6  # D of a float32 sigmoid can round to 0; log needs a floor


def trajectory_score(w: np.ndarray, traj: np.ndarray) -> np.ndarray:
    """Geometric mean of ``w`` over each trajectory (``traj``: trajectory index per transition,
    sorted), broadcast back to its transitions."""
    w = np.asarray(w, dtype=np.float64)
    starts, counts = runs(traj)
    log_mean = np.add.reduceat(np.log(np.clip(w, _FLOOR, 1.0)), starts) / counts
    return np.repeat(np.exp(log_mean), counts).astype(np.float32)
