"""DVC stage `imitate`: the final policy per method and seed (``imitate.algorithm``),
demonstrations sampled ∝ weight."""

import csv
import json
import time
from pathlib import Path

import numpy as np

from oodil.adversarial.selection import selection_rule
from oodil.config.settings import load_settings
from oodil.data import atomic_path, read_demos, read_weights, write_json
from oodil.imitators import imitator_for
from oodil.policy.imitation import ImitateJob, aligned_transitions
from oodil.reporting.statistics import mean_std
from oodil.runtime import paths, provenance
from oodil.runtime.job_cache import JobCache
from oodil.runtime.jobs import cost_and_timing, run_job
from oodil.runtime.parallel import run_jobs
from oodil.runtime.stage import run_stage
from oodil.scenarios import target_env

CURVE_FIELDS = ["step", "return_mean", "return_std", "success_rate", "success_std", "seeds"]


def main() -> None:
    settings = load_settings()
    provenance.check(settings.params, "transfer")
    methods = list(settings.methods)
    p = settings.imitate
    demos = read_demos(paths.DEMOS)
    env = target_env(settings.params)
    terminal = demos.terminal_transitions(env.max_episode_steps)
    _, traj = demos.transition_index()
    rule = selection_rule(p.select, p.checkpoint_every, p.holdout)
    imitator = imitator_for(settings, "imitate")
    jobs = []
    with atomic_path(paths.POLICY_MODELS) as models:
        models.mkdir()
        provenance.record(models, "imitate", settings.params)
        for method in methods:
            s, s_next, w = aligned_transitions(demos, read_weights(paths.weights_file(method)))
            for seed in p.seeds:
                held = rule.held_out(traj, seed)
                jobs.append(ImitateJob(method=method, seed=seed, s=s, s_next=s_next, weights=w,
                                       env=env, imitator=imitator, steps=p.steps,
                                       eval_every=p.eval_every, eval_episodes=p.eval_episodes,
                                       eval_seed=p.eval_seed,
                                       out_path=str(paths.policy_file(method, seed, models)),
                                       terminal=terminal, holdout=held, selection=rule,
                                       traj=traj))
        executor = settings.executor
        print(f"imitate: {len(jobs)} jobs ({len(methods)} methods x {len(p.seeds)} seeds) x "
              f"{p.steps} steps on {executor.describe()}", flush=True)
        start = time.perf_counter()
        cache = JobCache("imitate")
        results = list(run_jobs(run_job, jobs, executor, cache))
        cache.report()
        cost, timing = cost_and_timing(results, executor, time.perf_counter() - start)
        (models / "cost.json").write_text(json.dumps(cost, indent=2) + "\n")
        with open(models / "curves.csv", "w", newline="") as f:
            writer = csv.DictWriter(f, ["method", "seed", "step", "return_mean",
                                        "success_rate"], extrasaction="ignore")
            writer.writeheader()
            for r in sorted(results, key=lambda r: (r.method, r.seed)):
                for row in r.curve:
                    writer.writerow({"method": r.method, "seed": r.seed, **row})
    with atomic_path(paths.LEARNING_CURVES) as curves:
        curves.mkdir()
        for method in methods:
            write_curve(curves / f"{method}.csv", [r for r in results if r.method == method])
    write_json(paths.timing_file("imitate"), timing)
    cache.clear()
    print(f"imitate: done in {timing['wall_clock_s']:.0f} s -> {paths.POLICY_MODELS}/")


def write_curve(path: Path, results: list) -> None:
    """Mean and std over seeds at each evaluation step (every seed evaluates at the same steps,
    the last point at the end of training)."""
    n = min(len(r.curve) for r in results)
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, CURVE_FIELDS)
        writer.writeheader()
        for i in range(n):
            ret = np.array([r.curve[i]["return_mean"] for r in results])
            suc = mean_std([r.curve[i]["success_rate"] for r in results])
            writer.writerow({"step": int(np.mean([r.curve[i]["step"] for r in results])),
                             "return_mean": round(float(ret.mean()), 3),
                             "return_std": round(float(ret.std()), 3),
                             "success_rate": suc[0], "success_std": suc[1],
                             "seeds": len(results)})


if __name__ == "__main__":
    run_stage(main)
