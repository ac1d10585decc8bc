"""Clustering the demonstrations by mode (paper §4.1): fit, assign, save and reload."""

from __future__ import annotations

import numpy as np

from oodil.clustering.contrastive import Progress, train_contrastive
from oodil.clustering.kmeans import single_cluster, train_kmeans
from oodil.clustering.model import Assignment, ClusterModel
from oodil.config.settings import ClusterConfig
from oodil.data.demos import Demonstrations
from oodil.runtime.threads import one_torch_thread


def fit_clusters(demos: Demonstrations, cfg: ClusterConfig, seed: int,
                 progress: Progress | None = None) -> tuple[ClusterModel, Assignment]:
    """Fit the configured method and label every trajectory; also sets the "far" threshold.
    Runs in one torch thread, so the same seed gives the same clusters."""
    with one_torch_thread():
        if cfg.method == "contrastive":
            model = train_contrastive(demos, cfg, seed, progress=progress)
        elif cfg.method == "kmeans":
            model = train_kmeans(demos, cfg, seed)
        else:
            model = single_cluster(demos, cfg)
        assignment = model.assign(demos)
    model.far_threshold = float(np.quantile(assignment.distance, cfg.far_quantile))
    return model, assignment


__all__ = ["Assignment", "ClusterModel", "fit_clusters"]
