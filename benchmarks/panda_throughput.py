"""Panda push throughput on one core, in one run: the raw PyBullet env, the vector env GAIL
uses, the scripted demonstrator (its Jacobian controller included), demonstration generation
(rule episodes plus the replay on the target arm that decides `transferable`) and our GAIL.

    python benchmarks/panda_throughput.py [--steps 16384]

Prints steps/s and the ratio of each to the raw single env measured in this run.
"""

from __future__ import annotations

import argparse
import os
import time

import torch
from mujoco_throughput import (  # the same measurements as for MuJoCo
    our_gail,
    random_action_rate,
    vector_random_action_rate,
)

from oodil.config.compose import compose
from oodil.config.settings import GAILConfig
from oodil.envs.panda import PandaPushEnv, PandaVectorEnv
from oodil.reporting.tables import format_table
from oodil.scenarios.panda import PandaSource, ScriptedPush, generate_source, run_episode


def raw_single(disabled: tuple[int, ...], steps: int) -> float:
    env = PandaPushEnv(disabled)
    rate = random_action_rate(env, steps)
    env.close()
    return rate


def raw_vector(disabled: tuple[int, ...], n_envs: int, steps: int) -> float:
    env = PandaVectorEnv(n_envs, disabled)
    rate = vector_random_action_rate(env, steps)
    env.close()
    return rate


def scripted(disabled: tuple[int, ...], rule: str, steps: int) -> float:
    env = PandaPushEnv(disabled)
    push = ScriptedPush(rule)
    done, episode = 0, 0
    start = time.perf_counter()
    while done < steps:
        obs, *_ = run_episode(env, push, episode)
        done += len(obs) - 1
        episode += 1
    rate = done / (time.perf_counter() - start)
    env.close()
    return rate


def generation(target: tuple[int, ...], source: PandaSource) -> float:
    start = time.perf_counter()
    demos = generate_source(source, target, seed=0)
    return demos.n_transitions / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=16_384, help="training steps for GAIL")
    args = parser.parse_args()
    torch.set_num_threads(1)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    params = compose(["scenario=panda"])
    cfg = GAILConfig.from_params(params["gail"])
    target = tuple(params["panda"]["target"]["disabled"])
    raw = raw_single(target, 5_000)
    rows = [(f"raw env, arm {list(target)} disabled (single, random actions)", raw),
            (f"raw vector env (N={cfg.n_envs}, random actions)",
             raw_vector(target, cfg.n_envs, 5_000)),
            ("scripted push (straight), Jacobian controller", scripted(target, "straight",
                                                                        3_000)),
            ("demos: joint 6 arm, swing right, + replay on the target",
             generation(target, PandaSource("joint_6", (6,), "right", 3_000))),
            ("our GAIL (PPO + discriminator)", our_gail(params, cfg, args.steps))]
    print(f"Panda push, target joints {list(target)} disabled, one core, PyBullet DIRECT, "
          f"{cfg.n_envs} envs for GAIL (n_steps {cfg.n_steps}, batch {cfg.batch_size})")
    print(format_table([{"what": name, "steps/s": round(rate),
                         "ratio to raw": round(rate / raw, 3)} for name, rate in rows]))


if __name__ == "__main__":
    main()
