"""Does the new length reference keep the checkpoint the old one kept, for 0/1 and equal weights?

Replays finished grid runs instead of training them again: the reference is computed from the
run's pool with the rule before the change (each trajectory weighed by its mean weight) and
with today's ``demonstration_length`` (by its mean weight squared), and the kept checkpoint is
chosen again from the run's recorded checkpoint lengths. The imitator never reads the
reference, so equal references and an equal choice mean the rerun would keep the same policy.

    python experiments/length_reference_replay.py --demos <run's data/demos/demos.parquet> \
        --runs results/sweeps/hopper_table2_frozen/hopper_1-1-50-50_{naive_gail,oracle}_seed10
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import yaml
from length_reference import kept_index, references  # experiments/length_reference.py

from oodil.adversarial.selection import demonstration_length
from oodil.data.demos import read_demos
from oodil.weighting.methods.fixed import METHODS


def replay(run: Path, demos_path: Path) -> dict:
    (name,) = yaml.safe_load((run / "params.yaml").read_text())["methods"]
    method = next(m for m in METHODS if m.name == name)
    demos = read_demos(demos_path)
    trajectory_weights = method.weight(demos)
    _, traj = demos.transition_index()
    transitions = demos.lengths - 1  # closest_length counts a trajectory's transitions
    old = references(transitions, trajectory_weights)["weight"]  # the rule of 2026-12-24
    new, _ = demonstration_length(traj, trajectory_weights[traj].astype(np.float64))
    evaluated = json.loads((run / "metrics" / "evaluate.json").read_text())
    (per_seed,) = evaluated["methods"][method.name]["per_seed"]
    rows = per_seed["checkpoints"]
    lengths = np.array([row["episode_length"] for row in rows])
    recorded_gap_error = max(abs(abs(n - old) / old - row["length_gap"])
                             for n, row in zip(lengths, rows, strict=True))
    return {"run": run.name, "method": method.name, "reference_before": old,
            "reference_now": new, "bit_identical": old == new,
            "recorded_gaps_match_the_old_reference": bool(recorded_gap_error < 1e-3),
            "kept_step_recorded": per_seed["kept_step"],
            "kept_step_now": rows[kept_index(lengths, new)]["step"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--demos", type=Path, required=True)
    parser.add_argument("--runs", type=Path, nargs="+", required=True)
    args = parser.parse_args()
    print(json.dumps([replay(run, args.demos) for run in args.runs], indent=1))


if __name__ == "__main__":
    main()
