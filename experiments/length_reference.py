"""Which length should `closest_length` aim at under graded weights? (issue 1/4)

    python experiments/length_reference.py docs/experiments/checkpoint_signals_<name>.json

Reads a `checkpoint_signals.py` result (its runs' checkpoints: the deterministic length on
selection seeds, the true return on evaluation seeds; and each run's trajectories: length and
mean weight) and prints, per run, the checkpoint each candidate keeps and its true return:

- ``weight``: the reference frozen until 2026-12-25, Σ L·w / Σ w over trajectories (w: a
  trajectory's mean weight);
- ``weight_squared``: Σ L·w² / Σ w², the same for 0/1 and uniform weights (so `oracle` and
  `naive_gail` keep what they kept) and nearer the trajectories the weights trust most where
  they are graded; chosen 2026-12-25, and what
  `oodil.adversarial.selection.demonstration_length` computes since;
- ``mass``: Σ L·m / Σ m with m = w·L, the length as the demonstration batches see it;
- ``last``: the last checkpoint.

The choice is the rule's own (`oodil.adversarial.selection`). The true return is read for
judging only: run it on a validation pool.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from oodil.adversarial.selection import length_gaps, lowest_later
from oodil.reporting.tables import format_table


def references(lengths: np.ndarray, weights: np.ndarray) -> dict[str, float]:
    """Each candidate's reference length from the trajectories' lengths and mean weights."""
    mass = weights * lengths
    return {"weight": float((lengths * weights).sum() / weights.sum()),
            "weight_squared": float((lengths * weights ** 2).sum() / (weights ** 2).sum()),
            "mass": float((lengths * mass).sum() / mass.sum())}


def kept_index(lengths: np.ndarray, reference: float | None) -> int:
    """The checkpoint `closest_length` keeps for ``reference`` (its own rule); the last where
    ``reference`` is None."""
    if reference is None:
        return len(lengths) - 1
    return lowest_later(length_gaps(lengths, reference))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", nargs="+")
    args = parser.parse_args()
    rows = []
    for path in args.results:
        for run in json.loads(Path(path).read_text())["runs"]:
            traj = run["trajectories"]
            refs = references(np.asarray(traj["length"], dtype=float),
                              np.asarray(traj["mean_weight"], dtype=float))
            cap = max(traj["length"])  # probes are capped at the longest demonstration's
            length = np.minimum([p["length_det"] for p in run["points"]], cap)
            true = [p["true_return"] for p in run["points"]]
            row = {"weights": run["weights"].split("/")[-1], "seed": run["seed"],
                   "best": max(true)}
            for name, ref in {**refs, "last": None}.items():
                i = kept_index(length, ref)
                row[f"{name}_ref"] = "–" if ref is None else round(ref)
                row[f"{name}_kept"] = true[i]
            rows.append(row)
    print(format_table(rows))


if __name__ == "__main__":
    main()
