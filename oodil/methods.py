"""The methods the pipeline compares, and where each one's weights come from."""

from __future__ import annotations

import numpy as np

# method -> how its transferability is measured
CLUSTERED_GAIL = {"ours": "the cluster stage's assignments, one GAIL per cluster",
                  "ours_no_cluster": "one GAIL over all demonstrations (K = 1)"}
UNIFORM = {"naive_gail": "every transition weighted 1"}
METHODS = {**CLUSTERED_GAIL, **UNIFORM}


def check_methods(methods: list[str]) -> None:
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ValueError(f"unknown methods {unknown}; known: {', '.join(METHODS)}")
    if not methods:
        raise ValueError("params 'methods' lists no method")


def clusterings_for(methods: list[str], cluster_labels: np.ndarray) -> dict[str, np.ndarray]:
    """Cluster label per trajectory for every method that measures transferability by GAIL."""
    out = {}
    for m in methods:
        if m == "ours":
            out[m] = np.asarray(cluster_labels, dtype=np.int32)
        elif m == "ours_no_cluster":
            out[m] = np.zeros(len(cluster_labels), dtype=np.int32)
    return out
