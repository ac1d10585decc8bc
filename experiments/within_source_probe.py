"""Within-source ROC-AUC of `ours`' weights on a validation pool, for clustering settings and
both transfer scores (issue 2/6, item 7).

    python experiments/within_source_probe.py [--scenario driving] --pool mixed --seed 101 \\
        --setting base= --setting stride5=cluster.stride=5 [--final-seeds 0,1]
        [--workers 2] [--out FILE.json]

For every ``--setting NAME=OVERRIDE[,OVERRIDE...]`` (Hydra overrides on top of
``scenario=<scenario> seed=<seed>``, and ``driving_pool=<pool>`` on Driving): generate the
pool, cluster it, train the per-cluster GAILs of ``ours`` (the transfer stage's jobs), and read
the same discriminators' weights with ``transfer.score`` transition and trajectory. Prints, per
setting and score, the ROC-AUC against ``transferable`` overall and within each source that
holds both kinds of path, the share of the sampling mass on transferable transitions, and the
clusters' purity. MuJoCo pools need their experts: run it from a folder whose
``data/models/experts`` holds them. With ``--final-seeds``, the final GAIL (the imitate stage's
job) is trained on each score's weights per seed and its success rate (None on MuJoCo) and
return on 100 of the evaluate stage's episodes are printed too. Labels and true returns are
read here for the report only; a setting chosen from this output must be chosen on a
validation pool (a seed the reported replicates do not use).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from oodil.clustering import fit_clusters  # noqa: E402
from oodil.clustering.report import cluster_metrics  # noqa: E402
from oodil.config.compose import compose  # noqa: E402
from oodil.config.settings import ClusterConfig, Executor, GAILConfig  # noqa: E402
from oodil.imitators.ppo_gail import PPOGAIL  # noqa: E402
from oodil.policy.evaluation import evaluate_policy, evaluation_seed  # noqa: E402
from oodil.policy.imitation import ImitateJob, aligned_transitions, run_imitate_job  # noqa: E402
from oodil.reporting.statistics import weight_quality  # noqa: E402
from oodil.runtime.parallel import run_jobs  # noqa: E402
from oodil.runtime.paths import EXPERTS  # noqa: E402
from oodil.scenarios import build, target_env  # noqa: E402
from oodil.weighting.methods.clustered_gail import clustered_weights  # noqa: E402
from oodil.weighting.transfer import TransferJob, run_transfer_job, transfer_jobs  # noqa: E402


def final_success(job: ImitateJob) -> tuple[str, int, dict]:
    """The final GAIL on one score's weights, then 100 of the evaluate stage's episodes
    (``eval_seed`` holds their seed: the job has no learning curve)."""
    run_imitate_job(job)
    summary = evaluate_policy(job.out_path, job.env.make, 100, job.eval_seed).summary()
    return job.method, job.seed, {"success_rate": summary["success_rate"],
                                  "return_mean": round(float(summary["return_mean"]), 1)}


def probe(overrides: list[str], executor: Executor, scratch: Path,
          final_seeds: list[int]) -> dict:
    params = compose(overrides)
    demos, _ = build(params).generate(int(params["seed"]), EXPERTS)
    cfg = ClusterConfig.from_params(params["cluster"])
    seed = int(params["seed"])
    model, assignment = fit_clusters(demos, cfg, seed=seed)
    purity = cluster_metrics(demos, assignment, model)
    env = target_env(params)
    jobs: list[TransferJob] = transfer_jobs(
        demos, "ours", assignment.cluster, env, PPOGAIL(GAILConfig.for_transfer(params)),
        int(params["transfer"]["steps"]), seed, scratch)
    results = list(run_jobs(run_transfer_job, jobs, executor))
    out = {"purity_source": purity["purity_source"],
           "purity_transferable": purity.get("purity_transferable")}
    finals = []
    _, traj = demos.transition_index()
    terminal = demos.terminal_transitions(env.max_episode_steps)
    final_gail = PPOGAIL(GAILConfig.from_params(params["gail"]))
    for score in ("transition", "trajectory"):
        weights = clustered_weights(demos, assignment.cluster, results, score)
        q = weight_quality(demos, weights)
        mass = float(weights.weight[demos.transferable[traj]].sum() / weights.weight.sum())
        out[score] = {"roc_auc": q["roc_auc"], "within_source": q["roc_auc_within_source"],
                      "mass_transferable": round(mass, 4)}
        s, s_next, w = aligned_transitions(demos, weights)
        eval_seed = evaluation_seed(replicate=params["seed"],
                                    evaluate_seed=params["evaluate"]["seed"])
        finals += [ImitateJob(score, seed, s, s_next, w, env, final_gail,
                              int(params["imitate"]["steps"]), 0, 0, eval_seed,
                              str(scratch / f"{score}_{seed}.zip"), terminal=terminal)
                   for seed in final_seeds]
    for score, seed, final in run_jobs(final_success, finals, executor):
        out[score].setdefault("final", {})[seed] = final
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", default="driving")
    parser.add_argument("--pool", default="paper",
                        help="Driving: conf/driving_pool/<name>.yaml")
    parser.add_argument("--seed", type=int, required=True, help="the validation pool's seed")
    parser.add_argument("--setting", action="append", required=True,
                        help="NAME=OVERRIDE[,OVERRIDE...] (NAME= alone: the defaults)")
    parser.add_argument("--final-seeds", default="",
                        help="comma-separated seeds of the final GAIL per score (none: skip)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, help="write the figures as JSON")
    args = parser.parse_args()
    executor = Executor(n_workers=args.workers)
    figures = {}
    for spec in args.setting:
        name, _, overrides = spec.partition("=")
        extra = [o for o in overrides.split(",") if o]
        with tempfile.TemporaryDirectory(prefix="oodil-probe-") as scratch:
            pool = [f"driving_pool={args.pool}"] if args.scenario == "driving" else []
            figures[name] = probe([f"scenario={args.scenario}", *pool, f"seed={args.seed}",
                                   *extra],
                                  executor, Path(scratch),
                                  [int(x) for x in args.final_seeds.split(",") if x])
        print(f"{name} ({' '.join(extra) or 'defaults'}): {json.dumps(figures[name])}",
              flush=True)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"scenario": args.scenario, "pool": args.pool,
                                        "seed": args.seed,
                                        "settings": figures}, indent=2) + "\n")


if __name__ == "__main__":
    main()
