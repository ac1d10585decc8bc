"""The demos stage's rollouts of a MuJoCo expert: one episode after another (the rule, as the
stage ran before) against ``rollout_demos`` (episodes side by side), in one process.

    python benchmarks/expert_rollouts.py [--scenario hopper] [--source gravity_15]
        [--expert DIR] [--train-steps 20000] [--episodes 64] [--rounds 3] [--n-envs 32]
        [--threads N]

Without ``--expert`` a smoke expert is trained first (``--train-steps`` TRPO steps on the
source's dynamics, the scenario's settings otherwise); speed does not need a good one. The
arms run interleaved, their order alternating by round, on the demos stage's seeds:

* one at a time: a gymnasium env reset with seed + i per episode, SB3's ``predict`` per step;
* side by side: ``rollout_demos`` (``MujocoVectorEnv``, each row its own policy forward);
* batched forward: the same, with one ``predict`` over all rows of a step (not identical).

First prints how often a batched ``predict`` rounds an action otherwise than ``predict`` on
its row alone; then env steps/s per arm and round, the median ratio of each to one at a time,
whether each array equals the rule's byte for byte, and the returns' mean and std.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

from oodil import scenarios
from oodil.config.compose import compose
from oodil.config.settings import ExpertConfig
from oodil.data.demos import Demonstrations
from oodil.reporting.tables import format_table
from oodil.scenarios.experts import Expert, rollout_demos, save_expert, train_expert

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from rollout_reference import one_episode_after_another  # the rule, shared with the tests

FIELDS = ("traj_id", "offsets", "obs", "sim_state", "action", "reward")


class BatchedExpert(Expert):
    """The expert with one ``predict`` over all rows: faster, not the rule's bits."""

    def act(self, obs: np.ndarray) -> np.ndarray:
        x = np.clip((obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.eps),
                    -self.clip, self.clip)
        return self.model.predict(x, deterministic=True)[0]


def batch_rounding(expert: Expert, rows: int = 1024, sizes: tuple[int, ...] = (2, 8, 32, 128)
                   ) -> None:
    """How many actions of SB3's ``predict`` over a batch differ from ``predict`` on each row
    alone, and how many of ``Expert.act``'s do, on normal random observations."""
    obs = np.random.default_rng(0).normal(size=(rows, expert.obs_rms.mean.shape[0]))
    x = np.clip((obs - expert.obs_rms.mean) / np.sqrt(expert.obs_rms.var + expert.eps),
                -expert.clip, expert.clip)
    alone = np.concatenate([expert.model.predict(x[i:i + 1], deterministic=True)[0]
                            for i in range(rows)])
    for size in sizes:
        batched = np.concatenate([expert.model.predict(x[i:i + size], deterministic=True)[0]
                                  for i in range(0, rows, size)])
        act = np.concatenate([expert.act(obs[i:i + size]) for i in range(0, rows, size)])
        print(f"batches of {size}: predict differs from predict alone in "
              f"{(batched != alone).any(axis=1).sum()} of {rows} rows (max |diff| "
              f"{np.abs(batched - alone).max():.2g}); Expert.act in "
              f"{(act != alone).any(axis=1).sum()}")


def arrays_of(demos: Demonstrations) -> dict:
    return {f: getattr(demos, f) for f in FIELDS}


def md5(a: np.ndarray) -> str:
    return hashlib.md5(np.ascontiguousarray(a).tobytes()).hexdigest()[:10]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="hopper")
    ap.add_argument("--source", default="gravity_15")
    ap.add_argument("--expert", default=None, help="a saved expert's folder")
    ap.add_argument("--train-steps", type=int, default=20_000)
    ap.add_argument("--episodes", type=int, default=64)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--n-envs", type=int, default=None, help="rollout_demos' default if unset")
    ap.add_argument("--threads", type=int, default=None,
                    help="torch threads (default: torch's, as the demos stage runs)")
    args = ap.parse_args()
    if args.threads is not None:
        torch.set_num_threads(args.threads)
    print(f"torch threads: {torch.get_num_threads()}")
    params = compose([f"scenario={args.scenario}"])
    block = params[args.scenario]
    dynamics = scenarios.build(params).source(args.source).dynamics
    steps = int(block["demo_steps"])
    seed = 0  # the demos stage's first source under seed 0: seed * 100_000 + 0
    path = args.expert
    if path is None:
        path = tempfile.mkdtemp(prefix="oodil-smoke-expert-")
        cfg = ExpertConfig.from_params({**params["experts"], "steps": args.train_steps})
        start = time.perf_counter()
        save_expert(path, *train_expert(args.scenario, dynamics, cfg, seed=0))
        print(f"smoke expert: {args.train_steps} TRPO steps in "
              f"{time.perf_counter() - start:.0f} s -> {path}")
    expert, batched = Expert(path), BatchedExpert(path)
    batch_rounding(expert)
    extra = {} if args.n_envs is None else {"n_envs": args.n_envs}

    def side_by_side(e: Expert) -> Callable[[], tuple[dict, np.ndarray]]:
        def run() -> tuple[dict, np.ndarray]:
            demos, ret, _ = rollout_demos(e, args.scenario, dynamics, args.episodes, seed,
                                          args.source, steps=steps, **extra)
            return arrays_of(demos), ret
        return run

    arms = {"one at a time": lambda: one_episode_after_another(expert, args.scenario, dynamics,
                                                               args.episodes, seed, steps),
            "side by side": side_by_side(expert), "batched forward": side_by_side(batched)}
    rates: dict[str, list[float]] = {a: [] for a in arms}
    outputs: dict[str, tuple[dict, np.ndarray]] = {}
    for r in range(args.rounds):
        for arm in (list(arms) if r % 2 == 0 else list(arms)[::-1]):
            start = time.perf_counter()
            outputs[arm] = arms[arm]()
            seconds = time.perf_counter() - start
            n_steps = int(np.diff(outputs[arm][0]["offsets"]).sum()) - args.episodes
            rates[arm].append(n_steps / seconds)
            print(f"round {r + 1}: {arm}: {n_steps} env steps in {seconds:.2f} s")
    base = rates["one at a time"]
    rows = [{"arm": arm, "env steps/s per round": " / ".join(f"{x:,.0f}" for x in v),
             "median ratio to one at a time":
                 round(float(np.median([x / b for x, b in zip(v, base, strict=True)])), 2)}
            for arm, v in rates.items()]
    print(format_table(rows))
    ref, ref_ret = outputs["one at a time"]
    for arm in ("side by side", "batched forward"):
        got, ret = outputs[arm]
        same = [f for f in FIELDS if got[f].shape == ref[f].shape
                and got[f].dtype == ref[f].dtype and md5(got[f]) == md5(ref[f])]
        differing = {f: (f"max |diff| {np.nanmax(np.abs(got[f] - ref[f].astype(float))):.3g}"
                         if got[f].shape == ref[f].shape
                         else f"shape {got[f].shape}, the rule's {ref[f].shape}")
                     for f in FIELDS if f not in same}
        print(f"{arm}: byte-identical to the rule: {', '.join(same) or 'none'}; differing: "
              f"{differing or 'none'}")
        print(f"  returns: rule {ref_ret.mean():.2f} ± {ref_ret.std():.2f}, {arm} "
              f"{ret.mean():.2f} ± {ret.std():.2f}; identical: {md5(ret) == md5(ref_ret)}")
    print("md5 (rule): " + ", ".join(f"{f} {md5(ref[f])}" for f in FIELDS))


if __name__ == "__main__":
    main()
