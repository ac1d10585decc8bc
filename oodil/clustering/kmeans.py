"""The paper's K-means variant (Appendix C.6): k-means on down-sampled sub-trajectories.

Each sub-trajectory (same windows as the contrastive method) is flattened into one vector of its
normalised states; scikit-learn's KMeans clusters a sample of them. Trajectories are labelled by
the same majority vote as the contrastive method, so the two differ only in the representation.
"""

from __future__ import annotations

import numpy as np

from oodil.clustering.model import ClusterModel, normalisation
from oodil.clustering.windows import all_windows, trajectory_strides
from oodil.config.settings import ClusterConfig
from oodil.data.demos import Demonstrations


def train_kmeans(demos: Demonstrations, cfg: ClusterConfig, seed: int) -> ClusterModel:
    mean, std = normalisation(demos.obs)
    strides = trajectory_strides(demos.lengths, cfg.sub_length, cfg.stride)
    rows, _ = all_windows(demos.offsets, demos.lengths, strides, cfg.sub_length)
    rng = np.random.default_rng(seed)
    if len(rows) > cfg.kmeans_max_windows:
        rows = rows[np.sort(rng.choice(len(rows), cfg.kmeans_max_windows, replace=False))]
    x = (((demos.obs - mean) / std).astype(np.float32)[rows]).reshape(len(rows), -1)
    k = min(cfg.n_clusters, len(x))
    from sklearn.cluster import KMeans  # lazily: scikit-learn imports in ~1.8 s

    km = KMeans(n_clusters=k, n_init=4, random_state=seed).fit(x)
    return ClusterModel(cfg, demos.obs_dim, mean, std, km.cluster_centers_.astype(np.float32))


def single_cluster(demos: Demonstrations, cfg: ClusterConfig) -> ClusterModel:
    """The "w/o Cluster" ablation: every trajectory in cluster 0."""
    mean, std = normalisation(demos.obs)
    return ClusterModel(cfg, demos.obs_dim, mean, std, np.zeros((1, 1), dtype=np.float32))
