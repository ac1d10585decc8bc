"""DVC stage `transfer`: per-cluster GAIL in the target env; discriminators become weights."""

import json
import sys
import time
from pathlib import Path

from oodil.adversarial.gail import GAILConfig
from oodil.data import atomic_path, read_demos, write_weights
from oodil.data.assignments import read_assignments
from oodil.methods import check_methods, clusterings_for
from oodil.parallel import resolve_workers
from oodil.params import load_params, run_stage
from oodil.scenarios import target_env
from oodil.transfer import measure_transferability, uniform_weights


def main() -> None:
    params = load_params()
    methods = list(params["methods"])
    check_methods(methods)
    demos = read_demos("data/demos/demos.parquet")
    labels = read_assignments("data/clusters/assignments.parquet").labels_for(demos.traj_id)
    gail = GAILConfig.from_params(params["gail"])
    steps = int(params["transfer"]["steps"])
    env = target_env(params)
    workers = resolve_workers(params["n_workers"])
    clusterings = clusterings_for(methods, labels)
    n_jobs = sum(len(set(v.tolist())) for v in clusterings.values())
    print(f"transfer: {n_jobs} GAIL jobs x {steps} steps on {workers} workers", flush=True)
    start = time.perf_counter()

    def done(res) -> None:
        print(f"transfer: {res.method} cluster {res.cluster}: {res.env_steps} steps in "
              f"{res.seconds:.0f} s ({res.env_steps / res.seconds:.0f} steps/s), mean weight "
              f"{res.weights.mean():.3f}", file=sys.stderr, flush=True)

    with atomic_path("data/models/transfer") as models:
        models.mkdir()
        weights, results = measure_transferability(demos, clusterings, env, gail, steps,
                                                   int(params["seed"]), models, workers, done)
        cost = {"wall_clock_s": round(time.perf_counter() - start, 2), "workers": workers,
                "env_steps": sum(r.env_steps for r in results),
                "jobs": [{"method": r.method, "cluster": r.cluster, "env_steps": r.env_steps,
                          "seconds": round(r.seconds, 2)} for r in results]}
        (models / "cost.json").write_text(json.dumps(cost, indent=2) + "\n")
    with atomic_path("data/weights") as out:
        out.mkdir()
        for method in methods:
            w = weights.get(method) or uniform_weights(demos)
            write_weights(Path(out) / f"{method}.parquet", w,
                          trajectory_path=Path(out) / f"{method}_trajectories.parquet")
    print(f"transfer: done in {cost['wall_clock_s']:.0f} s -> data/weights/")


if __name__ == "__main__":
    run_stage(main)
