"""How far the clustering test's purity thresholds sit from what the code gets (issue 3/4):
``tests/test_clustering.py``'s contrastive-against-k-means case under other seeds, of the
clustering and of the synthetic pool, printed as a table.

    python experiments/test_margins.py --seeds 0 1 2 3 4 5 6 7 8 9
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_clustering import TINY, synthetic

from oodil.clustering import fit_clusters
from oodil.config.settings import ClusterConfig
from oodil.reporting.statistics import purity
from oodil.reporting.tables import format_table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = []
    for seed in args.seeds:
        demos, labels = synthetic(seed=seed)
        cfg = ClusterConfig(**{**TINY, "n_clusters": 5, "hidden": 64, "joint_iters": 300})
        _, a = fit_clusters(demos, cfg, seed=seed)
        _, km = fit_clusters(demos, ClusterConfig(**{**TINY, "n_clusters": 5,
                                                       "method": "kmeans"}), seed=seed)
        rows.append({"seed": seed, "contrastive": round(purity(a.cluster, labels), 3),
                     "kmeans": round(purity(km.cluster, labels), 3)})
        print(rows[-1], flush=True)
    print(format_table(rows))
    c = np.array([r["contrastive"] for r in rows])
    k = np.array([r["kmeans"] for r in rows])
    print(f"contrastive purity: min {c.min():.3f}, median {np.median(c):.3f} (test: >= 0.9); "
          f"gap to k-means: min {(c - k).min():.3f} (test: > 0.2)")


if __name__ == "__main__":
    main()
