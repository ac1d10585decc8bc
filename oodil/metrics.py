"""Quality figures: clustering against known labels, weights against the transferable flag."""

from __future__ import annotations

import numpy as np
from sklearn.metrics import normalized_mutual_info_score, roc_auc_score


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
    return float(normalized_mutual_info_score(np.asarray(label).astype(str), cluster))


def roc_auc(scores: np.ndarray, positive: np.ndarray) -> float:
    """ROC-AUC of scores against a boolean ground truth (NaN when only one class is present)."""
    positive = np.asarray(positive, dtype=bool)
    if positive.all() or not positive.any():
        return float("nan")
    return float(roc_auc_score(positive, scores))
