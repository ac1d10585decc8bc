"""DVC stage `evaluate`: every policy on fixed seeds of the target env, weight quality, cost."""

import csv
import json
import time
from pathlib import Path

from oodil import scenarios
from oodil.data import read_demos, read_weights, write_json
from oodil.evaluation import evaluate_policy, evaluation_seed
from oodil.methods import check_methods
from oodil.params import load_params
from oodil.plots import plot_learning_curves
from oodil.reporting import summarise_seeds, trajectory_weights, weight_quality
from oodil.stage import run_stage


def read_json(path: str) -> dict:
    return json.loads(Path(path).read_text())


def main() -> None:
    start = time.perf_counter()
    params = load_params()
    methods = list(params["methods"])
    check_methods(methods)
    p = params["evaluate"]
    demos = read_demos("data/demos/demos.parquet")
    env = scenarios.target_env(params)
    transfer_cost = read_json("data/models/transfer/cost.json")
    imitate_cost = read_json("data/models/policy/cost.json")
    results, quality, curves, traj_w = {}, {}, {}, {}
    for method in methods:
        per_seed = []
        for seed in params["imitate"]["seeds"]:
            r = evaluate_policy(f"data/models/policy/{method}/seed_{seed}.zip", env.make,
                                int(p["episodes"]), evaluation_seed(params))
            per_seed.append({"seed": int(seed), **{k: round(v, 4) if isinstance(v, float) else v
                                                   for k, v in r.summary().items()}})
        transfer_steps = sum(j["env_steps"] for j in transfer_cost["jobs"]
                             if j["method"] == method)
        imitate_steps = [j["env_steps"] for j in imitate_cost["jobs"] if j["method"] == method]
        results[method] = {**summarise_seeds(per_seed),
                           "env_steps_transfer": transfer_steps,
                           "env_steps_imitate_per_seed": max(imitate_steps)}
        weights = read_weights(f"data/weights/{method}.parquet")
        quality[method] = weight_quality(demos, weights)
        traj_w[method] = trajectory_weights(demos, weights)
        with open(f"data/plots/learning_curves/{method}.csv") as f:
            curves[method] = list(csv.DictReader(f))
    cluster = read_json("data/metrics/cluster.json")
    wall = {"cluster": cluster["wall_clock_s"], "transfer": transfer_cost["wall_clock_s"],
            "imitate": imitate_cost["wall_clock_s"],
            "evaluate": round(time.perf_counter() - start, 2)}
    write_json("data/metrics/evaluate.json", {"scenario": params["scenario"],
                                              "composition": scenarios.composition(params),
                                              "methods": results, "wall_clock_s": wall,
                                              "episodes": int(p["episodes"]),
                                              "eval_seed": evaluation_seed(params)})
    write_json("data/metrics/transfer.json", quality)
    plot_learning_curves(curves, Path("data/plots/learning_curves.png"))
    scenarios.build(params).plot_weights(demos, traj_w, Path("data/plots/weights.png"))
    for method, r in results.items():
        auc = quality[method].get("roc_auc")
        success = ("" if r["success_rate"] is None
                   else f"success {r['success_rate']:.3f} ± {r['success_std']:.3f}, ")
        print(f"evaluate: {method}: return {r['return_mean']:.1f} ± {r['return_std']:.1f}, "
              f"{success}weights ROC-AUC {auc}")


if __name__ == "__main__":
    run_stage(main)
