"""The field's statistics for few-run RL results (Agarwal et al., NeurIPS 2021, `rliable`).

rliable 1.2.0 needs ``arch < 8``, and every such ``arch`` fails to import with our pinned
pandas 3, so the three estimators are implemented here, as rliable defines them:

- **IQM**: the 25 % trimmed mean of all scores (``scipy.stats.trim_mean``, rliable's
  ``aggregate_iqm``);
- **probability of improvement** P(X > Y): per task the Mann-Whitney U statistic over
  ``n_x · n_y`` (ties count one half), averaged over tasks;
- **stratified bootstrap**, percentile method: each array's runs are resampled with
  replacement within each task (column), arrays independently of each other, as rliable's
  ``StratifiedBootstrap`` and ``StratifiedIndependentBootstrap`` do.

Scores are arrays of shape (runs, tasks). The bootstrap is seeded, so a report is the same
every time it is built from the same metrics.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.stats import trim_mean

REPS = 50_000  # rliable's default number of bootstrap replications
CHUNK = 5_000  # replications evaluated at once


def iqm(scores: np.ndarray, axis: int | None = None) -> np.ndarray:
    """Interquartile mean: the mean of the middle 50 % of all scores (along ``axis``)."""
    return trim_mean(scores, proportiontocut=0.25, axis=axis)


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """P(X > Y) + ½ P(X = Y) per task, averaged over tasks; x: (n_x, tasks), y: (n_y, tasks)."""
    return float(_poi(np.asarray(x, float)[None], np.asarray(y, float)[None])[0])


def _poi(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Batched over a leading axis: x (B, n_x, tasks), y (B, n_y, tasks) -> (B,)."""
    diff = x[:, :, None, :] - y[:, None, :, :]
    per_task = (diff > 0).mean(axis=(1, 2)) + 0.5 * (diff == 0).mean(axis=(1, 2))
    return per_task.mean(axis=1)


def _iqm_batched(x: np.ndarray) -> np.ndarray:
    """IQM of every resample: x (B, runs, tasks) -> (B,)."""
    return iqm(x.reshape(len(x), -1), axis=1)


def _resample(scores: np.ndarray, reps: int, rng: np.random.Generator) -> np.ndarray:
    """(reps, runs, tasks): each task's runs drawn with replacement, independently."""
    runs, tasks = scores.shape
    idx = rng.integers(0, runs, size=(reps, runs, tasks))
    return scores[idx, np.arange(tasks)[None, None, :]]


def bootstrap_ci(statistic: Callable[..., np.ndarray], *scores: np.ndarray,
                 reps: int = REPS, size: float = 0.95, seed: int = 0) -> tuple[float, float]:
    """Percentile interval of ``statistic`` (batched: arrays (B, runs, tasks) -> (B,)) over
    stratified bootstrap resamples of every array in ``scores``."""
    rng = np.random.default_rng(seed)
    arrays = [np.asarray(s, dtype=float) for s in scores]
    for a in arrays:
        if a.ndim != 2 or len(a) == 0:
            raise ValueError(f"scores must be (runs, tasks) with at least one run, got {a.shape}")
    values = []
    for start in range(0, reps, CHUNK):
        n = min(CHUNK, reps - start)
        values.append(statistic(*[_resample(a, n, rng) for a in arrays]))
    stats = np.concatenate(values)
    tail = 100 * (1 - size) / 2
    low, high = np.percentile(stats, [tail, 100 - tail])
    return float(low), float(high)


def iqm_with_ci(scores: np.ndarray, reps: int = REPS, seed: int = 0
                ) -> tuple[float, float, float]:
    """(IQM, CI low, CI high) of (runs, tasks) scores."""
    scores = np.asarray(scores, dtype=float)
    return (float(iqm(scores)), *bootstrap_ci(_iqm_batched, scores, reps=reps, seed=seed))


def improvement_with_ci(x: np.ndarray, y: np.ndarray, reps: int = REPS, seed: int = 0
                        ) -> tuple[float, float, float]:
    """(P(X > Y), CI low, CI high), the runs of x and y resampled independently."""
    return (probability_of_improvement(x, y),
            *bootstrap_ci(_poi, np.asarray(x, float), np.asarray(y, float), reps=reps,
                          seed=seed))
