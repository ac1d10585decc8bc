"""Every figure of merit we report: clustering against known labels, weights against the
`transferable` flag (ROC-AUC, overall and within each source), how the weights spread the
final GAIL's sampling mass (`sampling_diagnostics`), returns over seeds, and the
field's statistics for few-run RL results (Agarwal et al., NeurIPS 2021, `rliable`).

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

from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights, runs

REPS = 50_000  # rliable's default number of bootstrap replications
CHUNK = 5_000  # replications evaluated at once


def iqm(scores: np.ndarray, axis: int | None = None) -> np.ndarray:
    """Interquartile mean: the mean of the middle 50 % of all scores (along ``axis``)."""
    from scipy.stats import trim_mean  # lazily, as scikit-learn below: stages start faster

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


def purity(cluster: np.ndarray, label: np.ndarray) -> float:
    """Share of items whose cluster's majority label is their own label."""
    cluster = np.asarray(cluster)
    label = np.asarray(label)
    total = 0
    for k in np.unique(cluster):
        _, counts = np.unique(label[cluster == k], return_counts=True)
        total += counts.max()
    return float(total / len(label)) if len(label) else float("nan")


def cluster_purities(cluster: np.ndarray, label: np.ndarray) -> dict[int, float]:
    """Purity of each cluster on its own."""
    out = {}
    for k in np.unique(cluster):
        _, counts = np.unique(np.asarray(label)[cluster == k], return_counts=True)
        out[int(k)] = float(counts.max() / counts.sum())
    return out


def nmi(cluster: np.ndarray, label: np.ndarray) -> float:
    from sklearn.metrics import normalized_mutual_info_score

    return float(normalized_mutual_info_score(np.asarray(label).astype(str), cluster))


def roc_auc(scores: np.ndarray, positive: np.ndarray) -> float:
    """ROC-AUC of scores against a boolean ground truth (NaN when only one class is present)."""
    positive = np.asarray(positive, dtype=bool)
    if positive.all() or not positive.any():
        return float("nan")
    from sklearn.metrics import roc_auc_score

    return float(roc_auc_score(positive, scores))


def trajectory_weights(demos: Demonstrations, weights: Weights) -> np.ndarray:
    """Mean weight of each trajectory of ``demos`` (same order)."""
    view = weights.trajectory_view().to_pydict()
    lookup = dict(zip(view["traj_id"], view["mean_weight"], strict=True))
    return np.array([lookup[int(t)] for t in demos.traj_id], dtype=np.float64)


def sampling_diagnostics(demos: Demonstrations, weights: Weights,
                         start_group: np.ndarray | None = None) -> dict:
    """How batches drawn with p ∝ w spread over the pool. Label-free: the effective sample
    size (Σw)²/Σw² in transitions and in trajectories (of each trajectory's mass), the mass per
    cluster and on the second half of each trajectory's transitions (0.5 for uniform weights);
    with ``start_group`` (one label per trajectory of ``demos``) the mass per group. For
    evaluation only, where ``demos`` has labels: the mass on ``transferable`` trajectories."""
    w = np.asarray(weights.weight, dtype=np.float64)
    p = w / w.sum()
    starts, counts = runs(weights.traj_id)
    traj = np.repeat(np.arange(len(starts)), counts)
    mass = np.add.reduceat(p, starts)
    position = np.arange(len(w)) - starts[traj]
    index = {int(tid): i for i, tid in enumerate(demos.traj_id)}
    of_demos = np.array([index[int(t)] for t in weights.traj_id[starts]])
    out = {"ess_transitions": round(float(1 / (p ** 2).sum()), 1),
           "ess_trajectories": round(float(1 / (mass ** 2).sum()), 1),
           "transitions": len(w), "trajectories": len(starts),
           "mass_second_half": round(float(p[position >= counts[traj] / 2].sum()), 4),
           "mass_by_cluster": {str(int(k)): round(float(p[weights.cluster == k].sum()), 4)
                               for k in np.unique(weights.cluster)}}
    if start_group is not None:
        group = np.asarray(start_group)[of_demos]
        out["mass_by_start"] = {str(g): round(float(mass[group == g].sum()), 4)
                                for g in dict.fromkeys(np.asarray(start_group).tolist())}
    if demos.transferable is not None:
        out["mass_transferable"] = round(float(mass[demos.transferable[of_demos]].sum()), 4)
    return out


def weight_quality(demos: Demonstrations, weights: Weights,
                   start_group: np.ndarray | None = None) -> dict:
    """ROC-AUC of trajectory weights against ``transferable``, mean weight per source/cluster,
    and the sampling diagnostics (``start_group``: see `sampling_diagnostics`)."""
    w = trajectory_weights(demos, weights)
    out: dict = {}
    if demos.transferable is not None:
        out["roc_auc"] = round(roc_auc(w, demos.transferable), 4)
        # within a source that holds both kinds of path: the method's hard case
        out["roc_auc_within_source"] = {
            str(src): round(roc_auc(w[m], demos.transferable[m]), 4)
            for src in dict.fromkeys(demos.source.tolist())
            if 0 < demos.transferable[m := demos.source == src].mean() < 1}
        out["mean_weight_transferable"] = round(float(w[demos.transferable].mean()), 4) \
            if demos.transferable.any() else None
        out["mean_weight_not_transferable"] = round(float(w[~demos.transferable].mean()), 4) \
            if (~demos.transferable).any() else None
    out["mean_weight_by_source"] = {str(s): round(float(w[demos.source == s].mean()), 4)
                                    for s in dict.fromkeys(demos.source.tolist())}
    first = np.r_[0, np.flatnonzero(np.diff(weights.traj_id)) + 1]
    cluster_of = dict(zip(weights.traj_id[first].tolist(), weights.cluster[first].tolist(),
                          strict=True))
    clusters = np.array([cluster_of[int(t)] for t in demos.traj_id])
    out["mean_weight_by_cluster"] = {str(int(k)): round(float(w[clusters == k].mean()), 4)
                                     for k in np.unique(clusters)}
    out["sampling"] = sampling_diagnostics(demos, weights, start_group)
    return out


def summarise_seeds(per_seed: list[dict]) -> dict:
    """Mean ± std over training seeds of each seed's evaluation summary."""
    ret = np.array([r["return_mean"] for r in per_seed])
    suc = mean_std([r["success_rate"] for r in per_seed])
    return {"return_mean": round(float(ret.mean()), 2), "return_std": round(float(ret.std()), 2),
            "success_rate": suc[0], "success_std": suc[1],
            "return_std_over_episodes": round(float(np.mean([r["return_std"]
                                                             for r in per_seed])), 2),
            "seeds": len(per_seed), "per_seed": per_seed}


def mean_std(values: list[float | None], digits: int = 4) -> tuple[float | None, float | None]:
    """Mean and std, or (None, None) where a value is missing (a task without success flag)."""
    if any(v is None for v in values):
        return None, None
    arr = np.asarray(values, dtype=np.float64)
    return round(float(arr.mean()), digits), round(float(arr.std()), digits)
