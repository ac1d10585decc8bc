"""Which HalfCheetah sources can the (1, 1) target replay? Tracking error from sim_state.

    python benchmarks/halfcheetah_replay.py [--trajectories 3] [--steps 40] [--demos FILE]

For every source of the paper's setting (conf/scenario/halfcheetah.yaml) and of the physical
variant (halfcheetah_feasible.yaml): transitions of the source (random commands in [-1, 1],
episode seeds 0, 1, ...; or, with ``--demos``, the transitions of that demonstrations file,
e.g. a pipeline's data/demos/demos.parquet), and for each the target's best in-limit command
from the same simulator state (``oodil.envs.replay``). Prints per source its `transferable` label,
the median and 95th percentile of the relative tracking error ‖ŝ' − s'‖ / ‖s' − s‖, and the
share of its trajectories whose median error exceeds ``--threshold``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from oodil import scenarios
from oodil.config.compose import compose
from oodil.data import read_demos
from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.envs.replay import tracking_errors
from oodil.reporting.tables import format_table

CONFS = ("halfcheetah", "halfcheetah_feasible")


def random_transitions(dynamics: dict, trajectories: int, steps: int
                       ) -> list[tuple[np.ndarray, ...]]:
    """Per trajectory: (sim_state, s, s') of ``steps`` random-command steps of the source."""
    env = make_mujoco_env("halfcheetah", dynamics)
    out = []
    for ep in range(trajectories):
        rng = np.random.default_rng(ep)
        obs, info = env.reset(seed=ep)
        states, s, s_next = [], [], []
        for _ in range(steps):
            states.append(info["sim_state"])
            s.append(obs)
            obs, *_, info = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
            s_next.append(obs)
        out.append(tuple(map(np.asarray, (states, s, s_next))))
    return out


def file_transitions(path: str, source: str, trajectories: int, steps: int
                     ) -> list[tuple[np.ndarray, ...]]:
    """The first ``steps`` transitions of the first ``trajectories`` trajectories of a source."""
    demos = read_demos(path)
    if demos.sim_state is None:
        raise ValueError(f"{path} has no sim_state column: nothing to replay from")
    out = []
    for i in np.flatnonzero(demos.source == source)[:trajectories]:
        lo, hi = demos.offsets[i], demos.offsets[i] + min(demos.lengths[i] - 1, steps)
        out.append((demos.sim_state[lo:hi], demos.obs[lo:hi], demos.obs[lo + 1:hi + 1]))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--trajectories", type=int, default=3)
    parser.add_argument("--steps", type=int, default=40)
    parser.add_argument("--threshold", type=float, default=0.05)
    parser.add_argument("--demos", default=None, help="replay this file's transitions instead")
    args = parser.parse_args()
    rows = []
    for conf in CONFS:
        params = compose([f"scenario={conf}"])
        target = make_mujoco_env("halfcheetah", params["halfcheetah"]["target"])
        for src in scenarios.build(params, fraction=1.0).sources:
            start = time.perf_counter()
            parts = (file_transitions(args.demos, src.name, args.trajectories, args.steps)
                     if args.demos else
                     random_transitions(src.dynamics, args.trajectories, args.steps))
            if not parts:
                continue
            errors = [tracking_errors(target, *p) for p in parts]
            every = np.concatenate(errors)
            above = sum(bool(np.median(e) > args.threshold) for e in errors)
            rows.append({"setting": conf, "source": src.name,
                         "transferable": src.transferable, "transitions": len(every),
                         "median error": round(float(np.median(every)), 4),
                         "95th pct": round(float(np.percentile(every, 95)), 4),
                         f"trajectories > {args.threshold:g}": f"{above}/{len(errors)}",
                         "seconds": round(time.perf_counter() - start, 1)})
    print(format_table(rows))


if __name__ == "__main__":
    main()
