"""DVC stage `transfer`: every method's weights (per-cluster GAIL discriminators, baselines)."""

import json
import sys
import time
from pathlib import Path

from oodil.adversarial.gail import GAILConfig
from oodil.baselines.config import BaselineConfig
from oodil.clustering import ClusterConfig
from oodil.data import atomic_path, read_demos, write_weights
from oodil.data.assignments import read_assignments
from oodil.methods import check_methods
from oodil.parallel import Executor
from oodil.params import load_params
from oodil.scenarios import target_env
from oodil.stage import run_stage
from oodil.weighting import WeightSettings, cost_entry, method_weights


def main() -> None:
    params = load_params()
    methods = list(params["methods"])
    check_methods(methods)
    demos = read_demos("data/demos/demos.parquet")
    labels = read_assignments("data/clusters/assignments.parquet").labels_for(demos.traj_id)
    settings = WeightSettings(GAILConfig.for_transfer(params),
                              int(params["transfer"]["steps"]),
                              ClusterConfig.from_params(params["cluster"]),
                              BaselineConfig.from_params(params["baselines"]),
                              int(params["seed"]),
                              params["transfer"].get("score", "transition"))
    env = target_env(params)
    executor = Executor.from_params(params)
    print(f"transfer: weights of {', '.join(methods)} on {executor.describe()}", flush=True)
    start = time.perf_counter()

    def done(res) -> None:
        row = cost_entry(res)
        part = " ".join(f"{k} {v}" for k, v in row.items()
                        if k not in ("method", "env_steps", "seconds"))
        print(f"transfer: {row['method']} {part}: {row['env_steps']} steps in "
              f"{row['seconds']:.0f} s, mean weight {res.weights.mean():.3f}",
              file=sys.stderr, flush=True)

    with atomic_path("data/models/transfer") as models:
        models.mkdir()
        weights, results = method_weights(demos, methods, labels, env, settings, models,
                                          executor, done)
        cost = {"wall_clock_s": round(time.perf_counter() - start, 2),
                "workers": executor.n_workers, "executor": executor.kind,
                "env_steps": sum(r.env_steps for r in results),
                "jobs": [cost_entry(r) for r in results]}
        (models / "cost.json").write_text(json.dumps(cost, indent=2) + "\n")
    with atomic_path("data/weights") as out:
        out.mkdir()
        for method in methods:
            write_weights(Path(out) / f"{method}.parquet", weights[method],
                          trajectory_path=Path(out) / f"{method}_trajectories.parquet")
    print(f"transfer: done in {cost['wall_clock_s']:.0f} s -> data/weights/")


if __name__ == "__main__":
    run_stage(main)
