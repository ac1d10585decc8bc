"""The evaluate stage's figures of merit: returns over seeds, weight quality, cost."""

from __future__ import annotations

import numpy as np

from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights
from oodil.metrics import roc_auc


def trajectory_weights(demos: Demonstrations, weights: Weights) -> np.ndarray:
    """Mean weight of each trajectory of ``demos`` (same order)."""
    view = weights.trajectory_view().to_pydict()
    lookup = dict(zip(view["traj_id"], view["mean_weight"], strict=True))
    return np.array([lookup[int(t)] for t in demos.traj_id], dtype=np.float64)


def weight_quality(demos: Demonstrations, weights: Weights) -> dict:
    """ROC-AUC of trajectory weights against ``transferable``, mean weight per source/cluster."""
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
