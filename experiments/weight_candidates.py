"""Candidate transferability weightings on Driving validation pools (issue 1/5, items 3-4).

    # 1. per pool: the transfer GAILs of `ours` (its clusters) and of K = 1, saved once
    python experiments/weight_candidates.py transfer --pool mixed --seed 101 \\
        --config base= --config authors=transfer.starts=own,transfer.scaling=pool \\
        --out data/candidates
    # 2. every candidate's weights, diagnostics and final GAIL per seed
    python experiments/weight_candidates.py final --pool mixed --seed 101 --config base \\
        --candidates transition,trajectory_logit --final-seeds 0,1,2 --out data/candidates
    # 2b. more K = 1 GAILs (other seeds) for the k1ens_<rule> candidates
    python experiments/weight_candidates.py ensemble --pool mixed --seed 101 --config base
    # 3. the table over every pool and config done so far
    python experiments/weight_candidates.py table --out data/candidates

Phase ``transfer`` generates the pool, clusters it and runs the transfer stage's jobs of ``ours``
and ``ours_no_cluster`` under each ``--config NAME=OVERRIDES`` (Hydra overrides on top of
``driving_pool=<pool> seed=<seed>``); it saves the pool, the cluster labels and every transition's
logit of its cluster's D_k in ``<out>/<pool>_<seed>/<config>/``. Phase ``final`` turns those logits
into each candidate's weights (``oodil.weighting.transferability`` names the rules), prints the
label-free diagnostics and, for evaluation only, the mass on ``transferable``, and trains the
imitate stage's final GAIL per seed on them, with 100 of the evaluate stage's episodes
(``--checkpoint-every N``: with ``imitate.select: least_distinguishable``). Choose only on
validation pools: seeds the reported replicates do not use.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from oodil.adversarial.selection import selection_rule  # noqa: E402
from oodil.clustering import fit_clusters  # noqa: E402
from oodil.config.compose import compose  # noqa: E402
from oodil.config.settings import ClusterConfig, Executor, GAILConfig  # noqa: E402
from oodil.data.demos import Demonstrations, read_demos, write_demos  # noqa: E402
from oodil.data.weights import Weights  # noqa: E402
from oodil.imitators.ppo_gail import PPOGAIL  # noqa: E402
from oodil.policy.evaluation import evaluate_policy, evaluation_seed  # noqa: E402
from oodil.policy.imitation import ImitateJob, aligned_transitions, run_imitate_job  # noqa: E402
from oodil.reporting.statistics import weight_quality  # noqa: E402
from oodil.runtime.parallel import run_jobs  # noqa: E402
from oodil.runtime.paths import EXPERTS  # noqa: E402
from oodil.scenarios import build, target_env  # noqa: E402
from oodil.weighting.transfer import run_transfer_job, transfer_jobs  # noqa: E402
from oodil.weighting.transferability import transferability  # noqa: E402


def _overrides(pool: str, seed: int, extra: list[str]) -> list[str]:
    return ["scenario=driving", f"driving_pool={pool}", f"seed={seed}", *extra]


def transfer_phase(args: argparse.Namespace, executor: Executor) -> None:
    root = args.out / f"{args.pool}_{args.seed}"
    for spec in args.config:
        name, _, text = spec.partition("=")
        extra = [o for o in text.split(",") if o]
        out = root / name
        if (out / "logits.npz").exists():
            print(f"{out}: done", flush=True)
            continue
        out.mkdir(parents=True, exist_ok=True)
        params = compose(_overrides(args.pool, args.seed, extra))
        seed = int(params["seed"])
        demos, _ = build(params).generate(seed, EXPERTS)
        write_demos(out / "demos.parquet", demos)
        _, assignment = fit_clusters(demos, ClusterConfig.from_params(params["cluster"]),
                                     seed=seed)
        labels = assignment.cluster.astype(np.int32)
        env = target_env(params)
        gail = PPOGAIL(GAILConfig.for_transfer(params))
        steps = int(params["transfer"]["steps"])
        jobs = (transfer_jobs(demos, "ours", labels, env, gail, steps, seed, out / "ours",
                              **_job_settings(params, demos))
                + transfer_jobs(demos, "ours_no_cluster", np.zeros_like(labels), env, gail,
                                steps, seed, out / "k1", **_job_settings(params, demos)))
        rows, traj = demos.transition_index()
        logits = {m: np.zeros(len(rows), np.float32) for m in ("ours", "ours_no_cluster")}
        trans_cluster = {"ours": labels[traj], "ours_no_cluster": np.zeros(len(rows), int)}
        for res in run_jobs(run_transfer_job, jobs, executor):
            logits[res.method][trans_cluster[res.method] == res.cluster] = _logits(res)
            print(f"{name}: {res.method} cluster {res.cluster} {res.seconds:.0f} s", flush=True)
        np.savez(out / "logits.npz", labels=labels, **logits)
        (out / "overrides.json").write_text(json.dumps(extra) + "\n")


def ensemble_phase(args: argparse.Namespace, executor: Executor) -> None:
    """``--k1-seeds N`` more K = 1 GAILs on a pool's saved config (other seeds), their logits
    in ``k1_ensemble.npz`` beside ``logits.npz``."""
    folder = args.out / f"{args.pool}_{args.seed}" / args.config[0]
    target = folder / "k1_ensemble.npz"
    if target.exists():
        print(f"{target}: done", flush=True)
        return
    extra = json.loads((folder / "overrides.json").read_text())
    params = compose(_overrides(args.pool, args.seed, extra))
    demos = read_demos(folder / "demos.parquet")
    env = target_env(params)
    gail = PPOGAIL(GAILConfig.for_transfer(params))
    steps = int(params["transfer"]["steps"])
    zeros = np.zeros(demos.n_trajectories, np.int32)
    jobs = [job for i in range(1, args.k1_seeds + 1)
            for job in transfer_jobs(demos, f"k1_{i}", zeros, env, gail, steps,
                                     args.seed + ENSEMBLE_SEED_STRIDE * i,
                                     folder / f"k1_{i}", **_job_settings(params, demos))]
    logits = {res.method: _logits(res) for res in run_jobs(run_transfer_job, jobs, executor)}
    np.savez(target, **logits)


ENSEMBLE_SEED_STRIDE = 7919  # seeds of the extra K = 1 GAILs: seed + stride * i


def _job_settings(params: dict, demos: object) -> dict:
    """``transfer.starts`` and ``transfer.scaling``, as the transfer stage passes them."""
    block = params["transfer"]
    return {"starts": block.get("starts", "target"), "scaling": block.get("scaling", "cluster")}


def _logits(res: object) -> np.ndarray:
    """Per transition, D_k's logit (older results carry D itself)."""
    if hasattr(res, "logits"):
        return np.asarray(res.logits, np.float32)
    d = np.clip(np.asarray(res.weights, np.float64), 1e-12, 1 - 1e-7)
    return np.log(d / (1 - d)).astype(np.float32)


def candidate_weights(name: str, demos: Demonstrations, labels: np.ndarray,
                      ours: np.ndarray, k1: np.ndarray,
                      ensemble: list[np.ndarray] | None = None) -> Weights:
    """Candidate ``name``'s weights from the logits of ``ours``' D_k and of the K = 1 GAIL's D:
    a ``transfer.score`` rule on ``ours`` (``k1_<rule>``: on K = 1; ``balanced_<rule>``: each
    cluster's mass kept at its share of the transitions), ``floor`` (D, at least
    half its cluster's mean D), ``blend`` / ``blend_logit`` (the mean of ``ours`` and K = 1
    under trajectory_mean / trajectory_logit), or ``naive_gail`` and ``oracle``."""
    _, traj = demos.transition_index()
    if name == "naive_gail":
        w = np.ones(len(traj), np.float32)
    elif name == "oracle":
        w = demos.transferable[traj].astype(np.float32)
    elif name == "floor":
        d = transferability(ours, traj, "transition")
        trans_cluster = labels[traj]
        means = {k: d[trans_cluster == k].mean() for k in np.unique(trans_cluster)}
        w = np.maximum(d, 0.5 * np.vectorize(means.get)(trans_cluster)).astype(np.float32)
    elif name.startswith("balanced_"):  # each cluster keeps its uniform share of the mass
        w = transferability(ours, traj, name.removeprefix("balanced_")).astype(np.float64)
        trans_cluster = labels[traj]
        for k in np.unique(trans_cluster):
            m = trans_cluster == k
            w[m] *= m.sum() / max(w[m].sum(), 1e-12)
        w = w.astype(np.float32)
    elif name.startswith("blend"):
        rule = "trajectory_logit" if name == "blend_logit" else "trajectory_mean"
        w = (transferability(ours, traj, rule) + transferability(k1, traj, rule)) / 2
    elif name.startswith("k1ens_"):  # the mean over K = 1 GAILs of several seeds
        rule = name.removeprefix("k1ens_")
        w = np.mean([transferability(x, traj, rule) for x in [k1, *(ensemble or [])]], axis=0)
    elif name.startswith("k1_"):
        w = transferability(k1, traj, name.removeprefix("k1_"))
    else:
        w = transferability(ours, traj, name)
    return Weights.for_demos(demos, w, labels)


def final_success(job: ImitateJob) -> tuple[str, int, dict]:
    run_imitate_job(job)
    summary = evaluate_policy(job.out_path, job.env.make, 100, job.eval_seed).summary()
    return job.method, job.seed, {"success_rate": summary["success_rate"],
                                  "return_mean": round(float(summary["return_mean"]), 1)}


def final_phase(args: argparse.Namespace, executor: Executor) -> None:
    folder = args.out / f"{args.pool}_{args.seed}" / args.config[0]
    extra = json.loads((folder / "overrides.json").read_text())
    params = compose(_overrides(args.pool, args.seed, extra))
    demos = read_demos(folder / "demos.parquet")
    saved = np.load(folder / "logits.npz")
    ensemble = ([v for _, v in sorted(np.load(folder / "k1_ensemble.npz").items())]
                if (folder / "k1_ensemble.npz").exists() else None)
    env = target_env(params)
    start_groups = build(params).start_groups(demos)
    final_gail = GAILConfig.from_params(params["gail"], dict(
        (k, yaml.safe_load(v)) for k, v in (o.split("=", 1) for o in args.gail)), "--gail")
    terminal = demos.terminal_transitions(env.max_episode_steps)
    results_path = folder / "final.json"
    figures = json.loads(results_path.read_text()) if results_path.exists() else {}
    seeds = [int(x) for x in args.final_seeds.split(",") if x]
    _, traj = demos.transition_index()
    select = args.checkpoint_every > 0  # imitate.select least_distinguishable
    rule = selection_rule("least_distinguishable" if select else "last", args.checkpoint_every)
    eval_seed = evaluation_seed(replicate=params["seed"], evaluate_seed=params["evaluate"]["seed"])
    jobs = []
    for cand in args.candidates.split(","):
        weights = candidate_weights(cand, demos, saved["labels"], saved["ours"],
                                    saved["ours_no_cluster"], ensemble)
        key = cand + ("@ld" if select else "") + "".join(f"@{o}" for o in args.gail)
        entry = figures.setdefault(key, {"final": {}})
        entry["diagnostics"] = weight_quality(demos, weights, start_groups)
        s, s_next, w = aligned_transitions(demos, weights)
        jobs += [ImitateJob(key, seed, s, s_next, w, env, PPOGAIL(final_gail),
                            int(params["imitate"]["steps"]), 0, 0, eval_seed,
                            str(folder / "policies" / f"{key}_{seed}.zip"), terminal=terminal,
                            holdout=rule.held_out(traj, seed), selection=rule)
                 for seed in seeds if str(seed) not in entry["final"]]
    for cand, seed, final in run_jobs(final_success, jobs, executor):
        figures[cand]["final"][str(seed)] = final
        results_path.write_text(json.dumps(figures, indent=1) + "\n")
        print(f"{args.pool} {args.seed} {cand} seed {seed}: {final}", flush=True)
    results_path.write_text(json.dumps(figures, indent=1) + "\n")


def table_phase(args: argparse.Namespace) -> None:
    """Per (config, candidate): success per validation pool (the final seed that is the
    pool's seed) and its mean per pool kind, with the label-free sampling diagnostics
    averaged over pools; then every pool and weighting trained under 5 or more final seeds,
    with their spread. As Markdown, and as JSON with ``--table``."""
    rows: dict[tuple[str, str], dict] = {}
    spread = []
    for path in sorted(args.out.glob("*_*/*/final.json")):
        pool_seed, config = path.parent.parent.name, path.parent.name
        for cand, entry in json.loads(path.read_text()).items():
            row = rows.setdefault((config, cand), {"success": {}, "diagnostics": {}})
            for seed, final in entry["final"].items():
                if seed == pool_seed.split("_")[1]:
                    row["success"][pool_seed] = final["success_rate"]
            row["diagnostics"][pool_seed] = entry["diagnostics"]["sampling"]
            if len(entry["final"]) >= 5:
                vals = [f["success_rate"] for _, f in sorted(entry["final"].items(),
                                                             key=lambda kv: int(kv[0]))]
                spread.append((pool_seed, config, cand, vals))
    lines = ["| config | candidate | " + " | ".join(f"{k} success: per pool, mean"
                                                   for k in ("paper", "mixed"))
             + " | ESS / trajectories | mass on 2nd halves | mass on transferable |",
             "|---|---|---|---|---|---|---|"]
    for (config, cand), row in sorted(rows.items()):
        cells = []
        for kind in ("paper", "mixed"):
            vals = [v for k, v in sorted(row["success"].items()) if k.startswith(kind)]
            cells.append(" / ".join(f"{v:.2f}" for v in vals)
                         + (f" → {np.mean(vals):.2f}" if vals else ""))
        diag = list(row["diagnostics"].values())
        ess = np.mean([d["ess_trajectories"] / d["trajectories"] for d in diag])
        half = np.mean([d["mass_second_half"] for d in diag])
        mass = np.mean([d["mass_transferable"] for d in diag])
        lines.append(f"| {config} | `{cand}` | {cells[0]} | {cells[1]} | {ess:.2f} | "
                     f"{half:.2f} | {mass:.2f} |")
    lines += ["", "| pool | config | weighting | success per final seed | mean | std |",
              "|---|---|---|---|---|---|"]
    for pool_seed, config, cand, vals in spread:
        lines.append(f"| {pool_seed} | {config} | `{cand}` | "
                     f"{' / '.join(f'{v:.2f}' for v in vals)} | {np.mean(vals):.2f} | "
                     f"{np.std(vals, ddof=1):.2f} |")
    print("\n".join(lines))
    if args.table:
        args.table.write_text(json.dumps({f"{c}/{k}": v for (c, k), v in rows.items()},
                                         indent=1) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("phase", choices=("transfer", "ensemble", "final", "table"))
    parser.add_argument("--k1-seeds", type=int, default=3,
                        help="ensemble: extra K = 1 GAILs (other seeds) to average")
    parser.add_argument("--pool", default="paper")
    parser.add_argument("--seed", type=int)
    parser.add_argument("--config", action="append")
    parser.add_argument("--table", type=Path, help="table: also write the figures as JSON")
    parser.add_argument("--candidates", default="transition")
    parser.add_argument("--final-seeds", default="0")
    parser.add_argument("--checkpoint-every", type=int, default=0,
                        help="final GAIL: keep the least distinguishable checkpoint (key @ld)")
    parser.add_argument("--gail", action="append", default=[],
                        help="final GAIL: a gail setting KEY=VALUE (key @KEY=VALUE)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("data/candidates"))
    args = parser.parse_args()
    if args.phase == "table":
        table_phase(args)
        return
    if args.seed is None or not args.config:
        parser.error("transfer and final need --seed and --config")
    executor = Executor(n_workers=args.workers)
    {"transfer": transfer_phase, "ensemble": ensemble_phase,
     "final": final_phase}[args.phase](args, executor)


if __name__ == "__main__":
    main()
