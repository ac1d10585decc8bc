"""Scoring demonstrations from sources the pipeline never saw, without retraining (App. C.5).

    python benchmarks/score_new_sources.py [--models data/models] [--steps 100000]
                                           [--write data/extra/new_sources.parquet]

Generates Driving demonstrations from two source dynamics outside the training pool (a new
obstacle layout at the target's speed, and a new speed), about ``--steps`` transitions in all,
then scores them with the trained pipeline's clustering model and per-cluster discriminators
(``oodil.scoring``) and prints: mean weight and far-from-centre count per source, ROC-AUC of
the trajectory weights against the generator's ``transferable`` flag, and the time of the
scoring pass (median of 3, models already loaded) and of loading the models.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from oodil.config import compose
from oodil.data import write_demos
from oodil.envs.driving_world import DrivingDynamics
from oodil.report import format_table
from oodil.scenarios.driving import DrivingSource, generate_pool, source_name
from oodil.scoring import Scorer
from oodil.statistics import roc_auc

NEW_SOURCES = (DrivingDynamics((0.2, 0.4), 1.0),  # a new layout at the target's speed
               DrivingDynamics((0.5, 0.25), 3.0))  # a new speed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--models", default="data/models")
    parser.add_argument("--steps", type=int, default=100_000, help="transitions in all")
    parser.add_argument("--seed", type=int, default=123)
    parser.add_argument("--write", default=None, help="also save the new demonstrations here")
    args = parser.parse_args()
    params = compose([])
    target = DrivingDynamics.from_dict(params["driving"]["target"])
    sources = [DrivingSource(source_name(d), d, args.steps // len(NEW_SOURCES))
               for d in NEW_SOURCES]
    demos = generate_pool(sources, target, args.seed)
    demos.traj_id = demos.traj_id + 1_000_000  # keep clear of the training pool's ids
    if args.write:
        write_demos(args.write, demos)
    start = time.perf_counter()
    scorer = Scorer.load(args.models)
    load_s = time.perf_counter() - start
    times = []
    for _ in range(3):
        start = time.perf_counter()
        scored = scorer.score(demos)
        times.append(time.perf_counter() - start)
    rows = scored.source_summary(demos)
    mean_w = scored.trajectory_weights
    print(format_table(rows))
    print(f"ROC-AUC of trajectory weights vs transferable: "
          f"{roc_auc(mean_w, demos.transferable):.3f}")
    for src in dict.fromkeys(demos.source.tolist()):
        m = demos.source == src
        if 0 < demos.transferable[m].mean() < 1:
            print(f"  within {src}: {roc_auc(mean_w[m], demos.transferable[m]):.3f}")
    print(f"scoring {demos.n_transitions} transitions ({demos.n_trajectories} trajectories): "
          f"{np.median(times):.2f} s (median of 3); loading the models {load_s:.2f} s")


if __name__ == "__main__":
    main()
