"""Why Panda uses ``gail.terminal: bootstrap``: GAIL with the two terminal modes on the same
straight pushes, in the target arm, at the same budget.

    python experiments/panda_terminal_bias.py [--demo-steps 20000] [--steps 300000]

The push ends when the box reaches the goal. With ``end``, that end forfeits every later
(positive) GAIL reward, so the policy learns to stop the box short of the goal; ``bootstrap``
shows PPO every end as a time limit. Both modes train side by side (one core each) and are
evaluated on 20 fixed episodes with the true reward (evaluation only). Prints success rate,
return, the box's final x and the episode length of each.
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from oodil.adversarial.gail import GAILConfig, train_gail
from oodil.config import compose
from oodil.envs.panda import BOX_START, GOAL_X, PROGRESS_SCALE
from oodil.evaluation import evaluate
from oodil.inspect import format_table
from oodil.parallel import run_jobs
from oodil.scenarios import target_env
from oodil.scenarios.panda import PandaSource, generate_source

EPISODES, EVAL_SEED = 20, 777


@dataclass(frozen=True)
class Job:
    terminal: str
    s: np.ndarray
    s_next: np.ndarray
    params: dict
    steps: int


def run(job: Job) -> dict:
    cfg = dataclasses.replace(GAILConfig.from_params(job.params["gail"]), terminal=job.terminal)
    env = target_env(job.params)
    res = train_gail(env.make, job.s, job.s_next, None, cfg, job.steps, seed=0)
    ev = evaluate(lambda o: res.model.predict(o, deterministic=True)[0], env.make, EPISODES,
                  EVAL_SEED)
    # the return is box progress x PROGRESS_SCALE, plus 1000 at the goal or -1000 on a failure
    progress = np.where(ev.success, ev.returns - 1000.0,
                        np.where(ev.returns < -500.0, ev.returns + 1000.0, ev.returns))
    box_x = BOX_START[0] + progress / PROGRESS_SCALE
    return {"gail.terminal": job.terminal, "success": round(float(ev.success.mean()), 2),
            "return": f"{ev.returns.mean():.1f} ± {ev.returns.std():.1f}",
            f"box final x (goal {GOAL_X})": f"{box_x.mean():.3f} ± {box_x.std():.3f}",
            "episode length": round(float(ev.lengths.mean()), 1),
            "train s": round(res.seconds), "steps/s": round(res.env_steps / res.seconds)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--demo-steps", type=int, default=20_000,
                        help="transitions of straight pushes by the joint-1 arm")
    parser.add_argument("--steps", type=int, default=300_000, help="GAIL steps per mode")
    args = parser.parse_args()
    params = compose(["scenario=panda"])
    target = tuple(params["panda"]["target"]["disabled"])
    start = time.perf_counter()
    demos = generate_source(PandaSource("joint_1", (1,), "straight", args.demo_steps), target,
                            seed=0)
    s, s_next = demos.transitions()
    print(f"demos: {demos.n_trajectories} straight pushes of the joint-1 arm, "
          f"{demos.n_transitions} transitions, {demos.transferable.mean():.0%} transferable "
          f"({time.perf_counter() - start:.0f} s); GAIL {args.steps} steps per mode, "
          f"target joints {list(target)} disabled, goal x = {GOAL_X}", flush=True)
    jobs = [Job(mode, s, s_next, params, args.steps) for mode in ("end", "bootstrap")]
    results = sorted(run_jobs(run, jobs, 2), key=lambda r: r["gail.terminal"] != "end")
    print(format_table(results))
    print(f"wall-clock {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
