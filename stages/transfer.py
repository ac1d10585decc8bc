"""DVC stage `transfer`: every method's weights (per-cluster GAIL discriminators, baselines)."""

import json
import sys
import time

from oodil.config.settings import load_settings
from oodil.data import atomic_path, read_demos, write_json, write_weights
from oodil.data.assignments import read_assignments
from oodil.runtime import paths, provenance
from oodil.runtime.job_cache import JobCache
from oodil.runtime.jobs import cost_and_timing, cost_entry, timing_entry
from oodil.runtime.stage import run_stage
from oodil.scenarios import target_env
from oodil.weighting.registry import WeightSettings, method_weights


def main() -> None:
    settings = load_settings()
    methods = list(settings.methods)
    demos = read_demos(paths.DEMOS)
    labels = read_assignments(paths.ASSIGNMENTS).labels_for(demos.traj_id)
    weight_settings = WeightSettings.from_settings(settings)
    env = target_env(settings.params)
    executor = settings.executor
    print(f"transfer: weights of {', '.join(methods)} on {executor.describe()}", flush=True)
    start = time.perf_counter()
    cache = JobCache("transfer")

    def done(res) -> None:
        row = {**cost_entry(res), **timing_entry(res)}
        part = " ".join(f"{k} {v}" for k, v in row.items()
                        if k not in ("method", "env_steps", "seconds"))
        print(f"transfer: {row['method']} {part}: {row['env_steps']} steps in "
              f"{row['seconds']:.0f} s, mean weight {res.weights.mean():.3f}",
              file=sys.stderr, flush=True)

    with atomic_path(paths.TRANSFER_MODELS) as models:
        models.mkdir()
        weights, results = method_weights(demos, methods, labels, env, weight_settings, models,
                                          executor, done, cache)
        cache.report()
        cost, timing = cost_and_timing(results, executor, time.perf_counter() - start)
        (models / "cost.json").write_text(json.dumps(cost, indent=2) + "\n")
    with atomic_path(paths.WEIGHTS) as out:
        out.mkdir()
        provenance.record(out, "transfer", settings.params)
        for method in methods:
            write_weights(out / f"{method}.parquet", weights[method],
                          trajectory_path=out / f"{method}_trajectories.parquet")
    write_json(paths.timing_file("transfer"), timing)
    cache.clear()
    print(f"transfer: done in {timing['wall_clock_s']:.0f} s -> {paths.WEIGHTS}/")


if __name__ == "__main__":
    run_stage(main)
