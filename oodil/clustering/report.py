"""What the cluster stage reports: cluster sizes and purity / NMI against the known labels."""

from __future__ import annotations

import numpy as np

from oodil.clustering.model import Assignment, ClusterModel
from oodil.data.demos import Demonstrations
from oodil.reporting.statistics import cluster_purities, nmi, purity


def cluster_source_table(cluster: np.ndarray, source: np.ndarray,
                         transferable: np.ndarray | None = None) -> list[dict]:
    """One row per non-empty cluster: size, count per source, source purity (and transferable)."""
    sources = list(dict.fromkeys(np.asarray(source).tolist()))
    purities = cluster_purities(cluster, source)
    rows = []
    for k in np.unique(cluster):
        m = cluster == k
        row: dict = {"cluster": int(k), "trajectories": int(m.sum())}
        for s in sources:
            row[s] = int((source[m] == s).sum())
        row["source_purity"] = round(purities[int(k)], 4)
        if transferable is not None:
            row["share_transferable"] = round(float(transferable[m].mean()), 4)
        rows.append(row)
    return rows


def cluster_metrics(demos: Demonstrations, assignment: Assignment, model: ClusterModel
                    ) -> dict:
    cluster = assignment.cluster
    cfg = model.config
    iterations = cfg.pretrain_iters + cfg.joint_iters if cfg.method == "contrastive" else 0
    out: dict = {
        "method": cfg.method,
        "n_clusters_initial": len(model.centres),
        "non_empty_clusters": len(np.unique(cluster)),
        "trajectories_per_cluster": {str(int(k)): int((cluster == k).sum())
                                     for k in np.unique(cluster)},
        "purity_source": round(purity(cluster, demos.source), 4),
        "nmi_source": round(nmi(cluster, demos.source), 4),
    }
    if demos.transferable is not None:
        out["purity_transferable"] = round(purity(cluster, demos.transferable), 4)
    out["clusters"] = cluster_source_table(cluster, demos.source, demos.transferable)
    out["far_threshold"] = round(model.far_threshold, 6)
    out["iterations"] = iterations
    return out
