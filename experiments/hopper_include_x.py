"""Does the x-position belong in Hopper's observation? GAIL with and without it, same budget.

    python experiments/hopper_include_x.py --experts data/models/experts [--steps 500000]

Demonstrations: the two transferable sources' experts (gravity 15 and 9.8, the paper's 10
trajectories each), rolled out once with x stored; the "without x" arm drops that column, so
both arms imitate the same trajectories. Each arm trains GAIL in the target (gravity 12) with
the hopper scenario's gail settings, one seed per arm and the same seed; the trained policy is
evaluated on the target's true reward (deterministic, fixed seeds; evaluation only). The two
arms run side by side, one core each.
"""

from __future__ import annotations

import argparse

import numpy as np

from oodil.adversarial.gail import train_gail
from oodil.config.compose import compose
from oodil.config.settings import GAILConfig
from oodil.policy.evaluation import evaluate
from oodil.reporting.tables import format_table
from oodil.runtime.parallel import run_jobs
from oodil.scenarios import build, target_env
from oodil.scenarios.experts import Expert, rollout_demos


def arm(args: tuple) -> dict:
    include_x, s, s_next, steps, seed, episodes = args
    params = compose(["scenario=hopper", f"hopper.include_x={str(include_x).lower()}"])
    env = target_env(params)
    cfg = GAILConfig.from_params(params["gail"])
    result = train_gail(env.make, s, s_next, None, cfg, steps, seed)
    r = evaluate(lambda o: result.model.predict(o, deterministic=True)[0], env.make, episodes,
                 10_000).summary()
    return {"obs": "with x" if include_x else "without x", "obs_dim": s.shape[1],
            "return_mean": round(r["return_mean"], 1), "return_std": round(r["return_std"], 1),
            "episode_length": round(r["episode_length_mean"], 1),
            "steps/s": round(result.env_steps / result.seconds)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--experts", default="data/models/experts")
    parser.add_argument("--steps", type=int, default=500_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=10)
    args = parser.parse_args()
    scenario = build(compose(["scenario=hopper"]))
    parts = []
    for i, src in enumerate(s for s in scenario.sources if s.transferable):
        demos = rollout_demos(Expert(f"{args.experts}/{src.name}"), "hopper", src.dynamics,
                              src.demos, seed=50_000 + 1000 * i, source=src.name,
                              include_x=True).demos
        parts.append(demos.transitions())
    s = np.concatenate([p[0] for p in parts])
    s_next = np.concatenate([p[1] for p in parts])
    jobs = [(True, s, s_next, args.steps, args.seed, args.episodes),
            (False, s[:, 1:], s_next[:, 1:], args.steps, args.seed, args.episodes)]
    rows = sorted(run_jobs(arm, jobs, 2), key=lambda r: r["obs"])
    print(f"Hopper, target gravity 12, GAIL on the transferable sources' {len(s)} transitions, "
          f"{args.steps} steps, seed {args.seed}, {args.episodes} evaluation episodes")
    print(format_table(rows))


if __name__ == "__main__":
    main()
