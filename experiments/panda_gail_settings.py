"""Panda's GAIL settings (`gail.terminal`, `gail.disc_lr`) against one alternative each, on
pushes of one source arm, in the target arm, at the same budget.

    python experiments/panda_gail_settings.py [--seed 101] [--source joint_1]
        [--demo-steps 20000] [--steps 600000] [--gail-seeds 0 1] [--arms panda terminal_end]

Arms (each GAIL seed runs every arm; side by side, one core each):

* ``panda``: conf/scenario/panda.yaml as it is (`bootstrap`, `disc_lr` 1e-4);
* ``terminal_end``: `gail.terminal: end` — the push ends at the goal, and that end forfeits
  every later (positive) GAIL reward, so the policy may learn to stop the box short of it;
* ``disc_lr_1e-3``: the discriminator's learning rate 1e-3.

Every push of the source, as the demos stage generates them for pool ``--seed``, is used (the
replay labels are printed, not used). Each arm's
deterministic policy is evaluated with the true reward (evaluation only) on 10 fixed episodes
at each third of training and on 20 at the end; the pool seed should be one no reported table
uses (the Panda reports use seeds 0 and 1, 2, 3, ...; 101 is the validation pool).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from oodil.adversarial.gail import train_gail
from oodil.config.compose import compose
from oodil.config.settings import GAILConfig
from oodil.envs.panda import BOX_START, GOAL_X, PROGRESS_SCALE
from oodil.policy.evaluation import evaluate
from oodil.reporting.tables import format_table
from oodil.runtime.parallel import run_jobs
from oodil.scenarios import target_env
from oodil.scenarios.panda import PandaScenario, generate_source

ARMS: dict[str, dict] = {
    "panda": {},
    "terminal_end": {"terminal": "end"},
    "disc_lr_1e-3": {"disc_lr": 1e-3},
}
CURVE_EPISODES, FINAL_EPISODES, EVAL_SEED = 10, 20, 777


@dataclass(frozen=True)
class Job:
    arm: str
    gail_seed: int
    s: np.ndarray
    s_next: np.ndarray
    params: dict
    steps: int


def run(job: Job) -> dict:
    cfg = dataclasses.replace(GAILConfig.from_params(job.params["gail"]), **ARMS[job.arm])
    env = target_env(job.params)

    def success(model, episodes: int) -> float:
        ev = evaluate(lambda o: model.predict(o, deterministic=True)[0], env.make, episodes,
                      EVAL_SEED)
        return float(ev.success.mean())

    res = train_gail(env.make, job.s, job.s_next, None, cfg, job.steps, seed=job.gail_seed,
                     evaluator=lambda model, _d: {"success": success(model, CURVE_EPISODES)},
                     eval_every=job.steps // 3)
    ev = evaluate(lambda o: res.model.predict(o, deterministic=True)[0], env.make,
                  FINAL_EPISODES, EVAL_SEED)
    # the return is box progress x PROGRESS_SCALE, plus 1000 at the goal or -1000 on a failure
    progress = np.where(ev.success, ev.returns - 1000.0,
                        np.where(ev.returns < -500.0, ev.returns + 1000.0, ev.returns))
    box_x = BOX_START[0] + progress / PROGRESS_SCALE
    curve = ", ".join(f"{row['success']:.1f}" for row in res.curve[1:])
    return {"arm": job.arm, "gail seed": job.gail_seed,
            f"success ({CURVE_EPISODES} ep.) at each third": curve,
            f"success ({FINAL_EPISODES} ep.) at the end": round(float(ev.success.mean()), 2),
            f"box final x (goal {GOAL_X})": f"{box_x.mean():.3f} ± {box_x.std():.3f}",
            "episode length": round(float(ev.lengths.mean()), 1),
            "train s": round(res.seconds)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seed", type=int, default=101, help="the demonstration pool's seed")
    parser.add_argument("--source", default="joint_1", help="a source of conf/scenario/panda")
    parser.add_argument("--demo-steps", type=int, default=20_000,
                        help="transitions of the source's pushes")
    parser.add_argument("--steps", type=int, default=600_000, help="GAIL steps per arm")
    parser.add_argument("--gail-seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--arms", nargs="+", default=list(ARMS), choices=list(ARMS))
    args = parser.parse_args()
    params = compose(["scenario=panda"])
    scenario = PandaScenario.from_params(params["panda"])
    names = [s.name for s in scenario.sources]
    if args.source not in names:
        raise SystemExit(f"error: no Panda source {args.source!r}; the sources are "
                         f"{', '.join(names)}")
    source = dataclasses.replace(scenario.source(args.source), steps=args.demo_steps)
    target = scenario.target
    start = time.perf_counter()
    # the seed the demos stage gives this source in pool `args.seed` (PandaScenario.generate)
    demos = generate_source(source, target, args.seed * 100 + names.index(args.source))
    s, s_next = demos.transitions()
    print(f"demos: {demos.n_trajectories} {source.rule} pushes of the {args.source} arm "
          f"(pool seed {args.seed}), {demos.n_transitions} transitions, "
          f"{demos.transferable.mean():.0%} transferable by replay "
          f"({time.perf_counter() - start:.0f} s); GAIL {args.steps} steps per arm, "
          f"target joints {list(target)} disabled, goal x = {GOAL_X}", flush=True)
    jobs = [Job(arm, seed, s, s_next, params, args.steps)
            for seed in args.gail_seeds for arm in args.arms]
    results = sorted(run_jobs(run, jobs, 2),
                     key=lambda r: (args.arms.index(r["arm"]), r["gail seed"]))
    print(format_table(results))
    print(f"wall-clock {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
