"""DVC stage `evaluate`: every policy on fixed seeds of the target env, weight quality, cost."""

import csv
import json
import time
from pathlib import Path

from oodil import scenarios
from oodil.config.settings import load_settings
from oodil.data import read_demos, read_weights, write_json
from oodil.policy.evaluation import evaluate_policy, evaluation_seed
from oodil.reporting.plots import plot_learning_curves
from oodil.reporting.statistics import summarise_seeds, trajectory_weights, weight_quality
from oodil.runtime import paths, provenance
from oodil.runtime.stage import run_stage


def read_json(path: Path) -> dict:
    return json.loads(Path(path).read_text())


def kept_checkpoint(policy: Path) -> dict:
    """Where imitate kept a checkpoint, not the last policy: the step kept and every
    checkpoint's score under the rule (``distinguishability``, or ``episode_length`` and
    ``length_gap``), so a summary says why."""
    description = policy.with_suffix(".json")
    selection = read_json(description).get("selection") if description.exists() else None
    return ({"kept_step": selection["kept_step"], "checkpoints": selection["checkpoints"]}
            if selection else {})


def main() -> None:
    start = time.perf_counter()
    settings = load_settings()
    provenance.check(settings.params, "transfer", "imitate")
    params = settings.params
    eval_seed = evaluation_seed(replicate=settings.seed, evaluate_seed=settings.evaluate.seed)
    methods = list(settings.methods)
    demos = read_demos(paths.DEMOS)
    env = scenarios.target_env(params)
    transfer_cost = read_json(paths.TRANSFER_MODELS / "cost.json")
    imitate_cost = read_json(paths.POLICY_MODELS / "cost.json")
    results, quality, curves, traj_w = {}, {}, {}, {}
    start_groups = getattr(scenarios.build(params), "start_groups", lambda _: None)(demos)
    for method in methods:
        per_seed = []
        for seed in settings.imitate.seeds:
            r = evaluate_policy(paths.policy_file(method, seed), env.make,
                                settings.evaluate.episodes, eval_seed)
            per_seed.append({"seed": int(seed), **{k: round(v, 4) if isinstance(v, float) else v
                                                   for k, v in r.summary().items()},
                             **kept_checkpoint(paths.policy_file(method, seed))})
        transfer_steps = sum(j["env_steps"] for j in transfer_cost["jobs"]
                             if j["method"] == method)
        imitate_steps = [j["env_steps"] for j in imitate_cost["jobs"] if j["method"] == method]
        results[method] = {**summarise_seeds(per_seed),
                           "env_steps_transfer": transfer_steps,
                           "env_steps_imitate_per_seed": max(imitate_steps)}
        weights = read_weights(paths.weights_file(method))
        quality[method] = weight_quality(demos, weights, start_groups)
        traj_w[method] = trajectory_weights(demos, weights)
        with open(paths.learning_curve_file(method)) as f:
            curves[method] = list(csv.DictReader(f))
    write_json(paths.METRICS / "evaluate.json",
               {"scenario": scenarios.label(params), "composition": scenarios.composition(params),
                "methods": results,
                "episodes": settings.evaluate.episodes, "eval_seed": eval_seed})
    write_json(paths.METRICS / "transfer.json", quality)
    write_json(paths.timing_file("evaluate"), {"wall_clock_s": round(time.perf_counter() - start,
                                                                       2)})
    plot_learning_curves(curves, paths.PLOTS / "learning_curves.png")
    scenarios.build(params).plot_weights(demos, traj_w, paths.PLOTS / "weights.png")
    for method, r in results.items():
        auc = quality[method].get("roc_auc")
        success = ("" if r["success_rate"] is None
                   else f"success {r['success_rate']:.3f} ± {r['success_std']:.3f}, ")
        print(f"evaluate: {method}: return {r['return_mean']:.1f} ± {r['return_std']:.1f}, "
              f"{success}weights ROC-AUC {auc}")


if __name__ == "__main__":
    run_stage(main)
