"""Can the (1, 1) HalfCheetah replay a source whose one leg is stronger by a given factor?

    python experiments/halfcheetah_replay_gears.py [--factors 1.5 2] [--trajectories 3]

For each factor f, the sources (1, f) and (f, 1): random-command transitions from episode seeds
0, 1, ... and the target's best in-limit command from each simulator state, as
``benchmarks/halfcheetah_replay.py`` does for the conf's sources. Prints the median and 95th
percentile of the relative tracking error and the trajectories whose median exceeds 0.05.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from halfcheetah_replay import random_transitions  # the benchmark's transitions, shared

from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.envs.replay import tracking_errors


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--factors", type=float, nargs="+", default=[1.5, 2.0])
    parser.add_argument("--trajectories", type=int, default=3)
    parser.add_argument("--steps", type=int, default=40)
    args = parser.parse_args()
    target = make_mujoco_env("halfcheetah", {"leg_force": [1.0, 1.0]})
    for f in args.factors:
        for leg_force in ([1.0, f], [f, 1.0]):
            parts = random_transitions({"leg_force": leg_force}, args.trajectories, args.steps)
            errors = [tracking_errors(target, *p) for p in parts]
            every = np.concatenate(errors)
            above = sum(bool(np.median(e) > 0.05) for e in errors)
            print(f"{tuple(leg_force)}: median {np.median(every):.3f}, 95th percentile "
                  f"{np.percentile(every, 95):.3f}, trajectories > 0.05: {above}/{len(errors)}",
                  flush=True)


if __name__ == "__main__":
    main()
