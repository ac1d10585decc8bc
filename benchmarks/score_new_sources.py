"""Scoring demonstrations the pipeline never saw (App. C.5): are unseen dynamics flagged, and does
adapting rank them?

    python benchmarks/score_new_sources.py [--models data/models]
        [--pool data/demos/demos.parquet] [--steps 100000] [--no-adapt]

Run from a trained default (Driving) pipeline. Generates about ``--steps`` transitions from three
groups: **unseen dynamics** (two speeds no source drives, 2 and 3, and an obstacle layout no source
has, at the target's speed), **the pool's own sources** (new samples, other seeds) and **a new
demonstrator** (the pure-pursuit rule on the pool's own dynamics; the own sources' new samples
come from each source's own rule, controller and noise). Scores them with the trained
models and the pool's novelty score (``oodil.weighting.scoring``, ``oodil.weighting.novelty``) and
prints, per source, the share flagged ``far`` and the mean weight; whether >= 90 % of each
unseen-dynamics source and <= 5 % of each own source are flagged; the ROC-AUC of trajectory weights
against ``transferable`` before and after ``adapt`` with the env steps it cost; and the time of the
scoring pass.
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from oodil.config.settings import Settings, load_params
from oodil.data import read_demos
from oodil.envs.driving_world import DrivingDynamics
from oodil.reporting.statistics import roc_auc
from oodil.reporting.tables import format_table
from oodil.scenarios import build, target_env
from oodil.scenarios.driving import Demonstrator, DrivingSource, generate_pool, source_name
from oodil.weighting.adaptation import adapt
from oodil.weighting.method import WeightSettings
from oodil.weighting.scoring import Scorer

UNSEEN = (DrivingDynamics((0.2, 0.4), 1.0),  # a layout no source has, at the target's speed
          DrivingDynamics((0.5, 0.25), 3.0),  # a speed between the pool's 1 and 5
          DrivingDynamics((0.4, 0.25), 2.0))  # the target's layout at speed 2
PURSUIT = Demonstrator("pursuit", 1.0)


def new_sources(params: dict, steps: int) -> dict[str, tuple[str, DrivingSource]]:
    """name -> (group, source): a third of ``steps`` per group."""
    pool = build(params).sources
    out = {}
    for d in UNSEEN:
        out[source_name(d)] = ("unseen dynamics", DrivingSource(source_name(d), d,
                                                                steps // 3 // len(UNSEEN)))
    for s in pool:
        out[s.name] = ("pool's own source", DrivingSource(s.name, s.dynamics,
                                                          steps // 3 // len(pool),
                                                          s.demonstrator))
        name = f"{s.name}_pursuit"
        out[name] = ("new demonstrator", DrivingSource(name, s.dynamics,
                                                       steps // 3 // len(pool), PURSUIT))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--models", default="data/models")
    parser.add_argument("--pool", default="data/demos/demos.parquet")
    parser.add_argument("--steps", type=int, default=100_000, help="transitions in all")
    parser.add_argument("--seed", type=int, default=123)
    parser.add_argument("--no-adapt", action="store_true")
    args = parser.parse_args()
    params = load_params()  # the settings the models were trained with
    target = DrivingDynamics.from_dict(params["driving"]["target"])
    sources = new_sources(params, args.steps)
    demos = generate_pool([s for _, s in sources.values()], target, args.seed)
    demos.traj_id = demos.traj_id + 1_000_000  # keep clear of the training pool's ids
    start = time.perf_counter()
    scorer = Scorer.load(args.models, pool=read_demos(args.pool))
    load_s = time.perf_counter() - start
    start = time.perf_counter()
    scored = scorer.score(demos)
    score_s = time.perf_counter() - start
    w_before = scored.trajectory_weights
    info = None
    if not args.no_adapt:
        with tempfile.TemporaryDirectory() as out:
            adapted, info = adapt(scorer, demos, scored, target_env(params),
                                  WeightSettings.from_settings(Settings.from_params(params)),
                                  out, 2)
        w_after = adapted.trajectory_weights
    rows, verdicts = [], []
    for name, (group, _) in sources.items():
        m = demos.source == name
        flagged = float(scored.far[m].mean())
        row = {"source": name, "group": group, "trajectories": int(m.sum()),
               "share_transferable": round(float(demos.transferable[m].mean()), 3),
               "flagged": round(flagged, 3), "weight": round(float(w_before[m].mean()), 4)}
        if info is not None:
            row["weight_adapted"] = round(float(w_after[m].mean()), 4)
        rows.append(row)
        if group == "unseen dynamics":
            verdicts.append(f"{name}: {flagged:.1%} flagged (>= 90 %: "
                            f"{'holds' if flagged >= 0.9 else 'does not hold'})")
        elif group == "pool's own source":
            verdicts.append(f"{name} (new samples): {flagged:.1%} flagged (<= 5 %: "
                            f"{'holds' if flagged <= 0.05 else 'does not hold'})")
    print(format_table(rows))
    print("\n".join(verdicts))
    print(f"ROC-AUC of trajectory weights vs transferable, all {demos.n_trajectories} new "
          f"trajectories: {roc_auc(w_before, demos.transferable):.3f} as scored")
    if info is not None:
        print(f"  after adapting: {roc_auc(w_after, demos.transferable):.3f} (the "
              f"{info.flagged} far trajectories in {len(info.new_clusters)} new clusters, "
              f"{info.env_steps} env steps, {info.seconds:.0f} s of GAIL)")
    group_of = {name: group for name, (group, _) in sources.items()}
    groups = np.array([group_of[str(s)] for s in demos.source])
    for group in ("new demonstrator", "pool's own source"):
        near = (groups == group) & ~scored.far
        labels = demos.transferable[near]
        line = (f"ROC-AUC among the {int(near.sum())} not-far trajectories of the group "
                f"'{group}' ({int(labels.sum())} transferable): ")
        if labels.all() or not labels.any():
            print(line + "undefined (one class)")
            continue
        line += f"{roc_auc(w_before[near], labels):.3f} as scored"
        if info is not None:
            line += f", {roc_auc(w_after[near], labels):.3f} after adapting"
        print(line)
    print(f"scoring {demos.n_transitions} transitions: {score_s:.2f} s; loading the models and "
          f"fitting the novelty score on the pool: {load_s:.2f} s; novelty threshold "
          f"{scorer.novelty.threshold:.3f}")


if __name__ == "__main__":
    main()
