"""Steps/s of the single Driving env and of the vectorised one, measured in one run, one core.

    python benchmarks/env_throughput.py [--seconds 2]

Actions are uniform random steering (episodes end by crash, goal or time limit, so the
autoreset path is part of what is measured). Prints a table with each rate's ratio to the
single env measured in the same run.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from oodil.envs import DrivingEnv, DrivingVectorEnv
from oodil.reporting.tables import format_table


def single_rate(seconds: float) -> float:
    env = DrivingEnv()
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(100_000, 1)).astype(np.float32)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for a in actions[:2000]:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        steps += 2000
    return steps / (time.perf_counter() - start)


def vector_rate(n: int, seconds: float) -> float:
    env = DrivingVectorEnv(n)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(64, n, 1)).astype(np.float32)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for a in actions:
            env.step(a)
        steps += 64 * n
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=2.0, help="time per measurement")
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    base = single_rate(args.seconds)
    rows = [{"env": "DrivingEnv (single)", "N": 1, "car_steps_per_s": round(base),
             "ratio_to_single": 1.0}]
    for n in (1, 64, 1024, 4096):
        rate = vector_rate(n, args.seconds)
        rows.append({"env": "DrivingVectorEnv", "N": n, "car_steps_per_s": round(rate),
                     "ratio_to_single": round(rate / base, 1)})
    print(format_table(rows))


if __name__ == "__main__":
    main()
