"""Sub-trajectories ("windows"): ``length`` states spaced ``stride`` rows apart.

``stride`` 1 gives contiguous windows (the paper's reading of its number); a larger stride
down-samples (how the authors' code uses the same number). A trajectory too short for the
stride uses the largest stride that fits, so every trajectory with at least ``length`` states
works, whatever its length.
"""

from __future__ import annotations

import numpy as np


def trajectory_strides(lengths: np.ndarray, length: int, stride: int) -> np.ndarray:
    """The stride each trajectory uses: ``stride``, or less where the trajectory is short."""
    lengths = np.asarray(lengths)
    if (lengths < length).any():
        short = int(np.flatnonzero(lengths < length)[0])
        raise ValueError(f"trajectory #{short} has {int(lengths[short])} states, fewer than the "
                         f"sub-trajectory length {length}")
    if length == 1:
        return np.full(lengths.shape, stride, dtype=np.int64)
    return np.clip((lengths - 1) // (length - 1), 1, stride).astype(np.int64)


def window_rows(offsets: np.ndarray, traj: np.ndarray, start: np.ndarray, strides: np.ndarray,
                length: int) -> np.ndarray:
    """Row indices (n, length) of windows of trajectories ``traj`` beginning ``start`` states in."""
    steps = np.arange(length)[None, :] * strides[traj][:, None]
    return offsets[traj][:, None] + start[:, None] + steps


def max_start(lengths: np.ndarray, strides: np.ndarray, length: int) -> np.ndarray:
    """Largest start (in states) of a window in each trajectory."""
    return lengths - 1 - strides * (length - 1)


def sample_pairs(rng: np.random.Generator, offsets: np.ndarray, lengths: np.ndarray,
                 strides: np.ndarray, traj: np.ndarray, length: int
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Two independent random windows of each trajectory in ``traj`` (a positive pair each)."""
    hi = max_start(lengths, strides, length)[traj] + 1
    a = (rng.random(len(traj)) * hi).astype(np.int64)
    b = (rng.random(len(traj)) * hi).astype(np.int64)
    return (window_rows(offsets, traj, a, strides, length),
            window_rows(offsets, traj, b, strides, length))


def all_windows(offsets: np.ndarray, lengths: np.ndarray, strides: np.ndarray, length: int,
                spacing: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A fixed, deterministic cover of every trajectory by windows.

    Windows start every ``spacing`` states (default: half a window's span), the last one flush
    with the trajectory's end. Returns (rows (W, length), trajectory index (W,)).
    """
    hi = max_start(lengths, strides, length)
    traj_list, start_list = [], []
    for i, (h, s) in enumerate(zip(hi, strides, strict=True)):
        step = spacing or max(1, int(s) * (length - 1) // 2)
        starts = np.arange(0, h + 1, step)
        if starts[-1] != h:
            starts = np.append(starts, h)
        traj_list.append(np.full(len(starts), i))
        start_list.append(starts)
    traj = np.concatenate(traj_list).astype(np.int64)
    start = np.concatenate(start_list).astype(np.int64)
    return window_rows(offsets, traj, start, strides, length), traj
