"""Which GAIL settings learn Hopper from state-only demonstrations within the paper's budget?

    python experiments/hopper_gail_recipe.py --demos data/demos/demos.parquet [--steps 1000000]
        [--seeds 0 1]

GAIL on the transferable demonstrations only (an upper bound for `ours`), in the target
(gravity 12), one arm per recipe, run side by side one core each:

* ``before``: the settings used until the recipe was changed (16 discriminator steps per
  4,096-step rollout, 64-64 policy, gamma 0.99, lambda 0.95);
* ``fewer_disc_steps``: the same with 2 discriminator steps per rollout;
* ``hopper`` (conf/scenario/hopper.yaml): 2 discriminator steps, 256-256 policy, gamma 0.995,
  lambda 0.98.

Each arm is evaluated on the target's true reward (deterministic, fixed seeds; evaluation
only, nothing is chosen by it) at 8 points during training.
"""

from __future__ import annotations

import argparse
import dataclasses

from oodil.adversarial.gail import train_gail
from oodil.config import compose
from oodil.data import read_demos
from oodil.evaluation import evaluate
from oodil.parallel import run_jobs
from oodil.report import format_table
from oodil.scenarios import target_env
from oodil.settings import GAILConfig

ARMS = {
    "before": {"disc_updates": 16, "policy_hidden": (64, 64), "gamma": 0.99,
               "gae_lambda": 0.95},
    "fewer_disc_steps": {"disc_updates": 2, "policy_hidden": (64, 64), "gamma": 0.99,
                         "gae_lambda": 0.95},
    "hopper": {},
}


def arm(args: tuple) -> dict:
    name, s, s_next, steps, seed, episodes = args
    params = compose(["scenario=hopper"])
    env = target_env(params)
    cfg = dataclasses.replace(GAILConfig.from_params(params["gail"]), **ARMS[name])

    def evaluator(model, _disc) -> dict:
        r = evaluate(lambda o: model.predict(o, deterministic=True)[0], env.make, episodes,
                     10_000).summary()
        return {"return_mean": r["return_mean"], "length": r["episode_length_mean"]}

    result = train_gail(env.make, s, s_next, None, cfg, steps, seed, evaluator=evaluator,
                        eval_every=steps // 8)
    curve = result.curve
    return {"recipe": name, "seed": seed,
            **{f"{row['step'] // 1000}k": round(row["return_mean"]) for row in curve[1:]},
            "best_length": max(row["length"] for row in curve),
            "steps/s": round(result.env_steps / result.seconds)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--demos", default="data/demos/demos.parquet",
                        help="the Hopper pipeline's demonstrations (needs `transferable`)")
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0],
                        help="GAIL seeds; every arm runs under each")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--arms", nargs="*", default=list(ARMS), choices=list(ARMS))
    args = parser.parse_args()
    demos = read_demos(args.demos)
    if demos.transferable is None:
        raise SystemExit("error: the demonstrations have no 'transferable' column")
    rows, traj = demos.transition_index()
    s, s_next = demos.transitions(rows[demos.transferable[traj]])
    jobs = [(name, s, s_next, args.steps, seed, args.episodes)
            for seed in args.seeds for name in args.arms]
    results = sorted(run_jobs(arm, jobs, 2),
                     key=lambda r: (args.arms.index(r["recipe"]), r["seed"]))
    print(f"Hopper, target gravity 12, GAIL on the transferable sources' {len(s)} transitions "
          f"of {args.demos}, {args.steps} steps, seeds {args.seeds}; return "
          f"({args.episodes} episodes) at each step")
    print(format_table(results))


if __name__ == "__main__":
    main()
