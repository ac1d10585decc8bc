"""How far two of the suite's thresholds sit from what the code gets (issue 3/4), under seeds
the tests do not use: ``tests/test_clustering.py``'s contrastive-against-k-means purities
(the clustering and the synthetic pool under each seed), and ``tests/test_scoring.py``'s
ROC-AUC of ``ours`` on the tiny Driving pool (its whole demos -> transfer fixture under each
``seed``), printed as tables.

    python experiments/test_margins.py --seeds 0 1 2 3 4 5 6 7 8 9 [--scoring-seeds 0 1 2]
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
    parser.add_argument("--scoring-seeds", type=int, nargs="*", default=[])
    args = parser.parse_args()
    if args.scoring_seeds:
        scoring_margins(args.scoring_seeds)
        return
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


def scoring_margins(seeds: list[int]) -> None:
    import tempfile

    from conftest import run_stage
    from test_scoring import PARAMS

    from oodil.data import read_demos, read_weights
    from oodil.reporting.statistics import weight_quality

    rows = []
    for seed in seeds:
        with tempfile.TemporaryDirectory() as work:
            params = {**PARAMS, "seed": seed}
            for stage in ("demos", "cluster", "transfer"):
                run = run_stage(Path(work), stage, params if stage == "demos" else None)
                if run.returncode != 0:
                    raise SystemExit(f"{stage}: {run.stderr}")
            demos = read_demos(Path(work) / "data/demos/demos.parquet")
            q = weight_quality(demos, read_weights(Path(work) / "data/weights/ours.parquet"))
        rows.append({"seed": seed, "roc_auc": round(q["roc_auc"], 3)})
        print(rows[-1], flush=True)
    print(format_table(rows))
    print(f"ours ROC-AUC: min {min(r['roc_auc'] for r in rows):.3f} (test: >= 0.8)")


if __name__ == "__main__":
    main()
