"""Which GAIL settings learn a scenario's target from state-only demonstrations in a budget?

    python experiments/gail_recipe.py --scenario hopper --demos data/demos/demos.parquet
        [--steps 1000000] [--seeds 0 1] [--arms before hopper]

GAIL on the transferable demonstrations only (an upper bound for `ours`), in the target, one
arm per recipe on top of the scenario's composed ``gail`` block, run side by side one core
each. Run it on a validation pool (docs/protocol.md), never on a pool that is reported.

Hopper (target gravity 12):

* ``before``: the settings used until the recipe was changed (16 discriminator steps per
  4,096-step rollout, 64-64 policy, gamma 0.99, lambda 0.95);
* ``fewer_disc_steps``: the same with 2 discriminator steps per rollout;
* ``hopper`` (conf/scenario/hopper.yaml): 2 discriminator steps, 256-256 policy, gamma 0.995,
  lambda 0.98.

Pendulum (scenario gym, conf/scenario/pendulum.yaml):

* ``pendulum``: the conf as it is;
* ``rlzoo_ppo``: rl-zoo's PPO settings for Pendulum-v1 that our PPO takes (gamma 0.9,
  learning rate 1e-3, 10 epochs; not its state-dependent exploration);
* ``rlzoo_ppo_fewer_disc_steps``: the same with 2 discriminator steps per rollout.

Each arm is evaluated on the target's true reward (deterministic, fixed seeds; evaluation
only, nothing is chosen by it) at 8 points during training.
"""

from __future__ import annotations

import argparse
import dataclasses

from oodil.adversarial.gail import train_gail
from oodil.config.compose import compose
from oodil.config.settings import GAILConfig
from oodil.data import read_demos
from oodil.policy.evaluation import evaluate
from oodil.reporting.tables import format_table
from oodil.runtime.parallel import run_jobs
from oodil.scenarios import target_env

RLZOO_PENDULUM = {"gamma": 0.9, "learning_rate": 1e-3, "n_epochs": 10}
ARMS = {
    "hopper": {
        "before": {"disc_updates": 16, "policy_hidden": (64, 64), "gamma": 0.99,
                   "gae_lambda": 0.95},
        "fewer_disc_steps": {"disc_updates": 2, "policy_hidden": (64, 64), "gamma": 0.99,
                             "gae_lambda": 0.95},
        "hopper": {},
    },
    "pendulum": {
        "pendulum": {},
        "rlzoo_ppo": RLZOO_PENDULUM,
        "rlzoo_ppo_fewer_disc_steps": {**RLZOO_PENDULUM, "disc_updates": 2},
    },
}


def arm(args: tuple) -> dict:
    scenario, name, s, s_next, steps, seed, episodes = args
    params = compose([f"scenario={scenario}"])
    env = target_env(params)
    cfg = dataclasses.replace(GAILConfig.from_params(params["gail"]), **ARMS[scenario][name])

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
    parser.add_argument("--scenario", choices=list(ARMS), default="hopper",
                        help="conf/scenario/<name>.yaml: the target and the base settings")
    parser.add_argument("--demos", default="data/demos/demos.parquet",
                        help="that scenario's demonstrations (needs `transferable`)")
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0],
                        help="GAIL seeds; every arm runs under each")
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--arms", nargs="*", default=None,
                        help="recipes to run (default: all of the scenario's)")
    args = parser.parse_args()
    arms = args.arms or list(ARMS[args.scenario])
    unknown = sorted(set(arms) - set(ARMS[args.scenario]))
    if unknown:
        raise SystemExit(f"error: {args.scenario} has no arms {unknown}; it has "
                         f"{list(ARMS[args.scenario])}")
    demos = read_demos(args.demos)
    if demos.transferable is None:
        raise SystemExit("error: the demonstrations have no 'transferable' column")
    rows, traj = demos.transition_index()
    s, s_next = demos.transitions(rows[demos.transferable[traj]])
    jobs = [(args.scenario, name, s, s_next, args.steps, seed, args.episodes)
            for seed in args.seeds for name in arms]
    results = sorted(run_jobs(arm, jobs, 2),
                     key=lambda r: (arms.index(r["recipe"]), r["seed"]))
    print(f"{args.scenario}, GAIL on the transferable sources' {len(s)} transitions "
          f"of {args.demos}, {args.steps} steps, seeds {args.seeds}; return "
          f"({args.episodes} episodes) at each step")
    print(format_table(results))


if __name__ == "__main__":
    main()
