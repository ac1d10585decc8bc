"""Time to quality on the default Driving pool: today's GAIL settings against the new ones.

    dvc repro cluster        # the default pool and its clusters, once
    python benchmarks/time_to_quality.py [--seeds 5] [--workers 2] [--every 8192]
                                         [--csv FILE] [-S gail.n_envs=256 ...]

Both settings run in one process pool, their jobs interleaved, so a busy machine slows both.
For every seed and setting:

(a) transfer: the per-cluster GAILs of ``ours`` (the transfer stage's jobs and seeds). Every
    ``--every`` env steps each cluster's discriminator scores its cluster's transitions; the
    checkpoint's weights are assembled as the stage assembles them and their ROC-AUC is taken
    against ``transferable`` (labels read here, by the benchmark, never by training). Time to
    quality is the first checkpoint with ROC-AUC >= 0.95: the env steps and the training
    seconds summed over the clusters (core-seconds; the stage's wall-clock on W workers is
    about this / W), evaluations excluded.
(b) imitate: the final ``ours`` GAIL on that seed's transfer weights at the end of its budget.
    Every ``--eval-every`` env steps the deterministic policy drives ``--eval-episodes`` target
    episodes (true reward, evaluation only, as the learning curve); time to quality is the
    first point with success >= 0.85, in env steps and training seconds.

Final quality: the weights' ROC-AUC at the end of the transfer budget, and the success rate of
the final policy on the evaluate stage's episodes (``evaluate.episodes`` from
``evaluate.seed``). A setting that never reaches a threshold counts as its whole budget and is
marked. Prints one row per setting (mean and min-max over seeds) and the ratios new / today.
"""

from __future__ import annotations

import argparse
import atexit
import csv
import dataclasses
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from oodil.adversarial.gail import train_gail  # noqa: E402
from oodil.config.compose import compose  # noqa: E402
from oodil.config.settings import Executor, GAILConfig  # noqa: E402
from oodil.data import read_demos  # noqa: E402
from oodil.data.assignments import read_assignments  # noqa: E402
from oodil.imitators.ppo_gail import PPOGAIL  # noqa: E402
from oodil.policy.evaluation import evaluate_policy  # noqa: E402
from oodil.policy.imitation import ImitateJob, aligned_transitions, run_imitate_job  # noqa: E402
from oodil.reporting.statistics import weight_quality  # noqa: E402
from oodil.reporting.tables import format_table  # noqa: E402
from oodil.runtime.parallel import run_jobs  # noqa: E402
from oodil.scenarios import TargetEnv, target_env  # noqa: E402
from oodil.weighting.methods.clustered_gail import clustered_weights  # noqa: E402
from oodil.weighting.transfer import TransferJob, TransferResult, transfer_jobs  # noqa: E402

AUC_TARGET = 0.95
SUCCESS_TARGET = 0.85
# The settings of main before issue 20 (the gail block and budgets of conf/config.yaml then).
TODAY = {"gail": {"n_envs": 32, "n_steps": 128, "batch_size": 1024, "n_epochs": 5,
                  "learning_rate": 3e-4, "disc_lr": 1e-3, "disc_updates": 16,
                  "disc_batch": 1024},
         "transfer": {"steps": 600_000}, "imitate": {"steps": 1_500_000}}


@dataclass(frozen=True)
class Setting:
    name: str
    transfer_gail: GAILConfig  # the per-cluster GAILs (gail with transfer.gail on top)
    imitate_gail: GAILConfig  # the final GAIL (gail)
    transfer_steps: int
    imitate_steps: int


def settings(params: dict) -> list[Setting]:
    today = GAILConfig.from_params({**params["gail"], **TODAY["gail"]})
    return [Setting("today", today, today, TODAY["transfer"]["steps"],
                    TODAY["imitate"]["steps"]),
            Setting("new", GAILConfig.for_transfer(params),
                    GAILConfig.from_params(params["gail"]),
                    int(params["transfer"]["steps"]), int(params["imitate"]["steps"]))]


def warm_up() -> None:
    """Pay a worker's one-off imports (torch.optim pulls in torch._dynamo, ~1 s) before any
    clock starts, so whichever setting runs first in a worker is not charged for them."""
    torch.optim.Adam([torch.zeros(1, requires_grad=True)])


@dataclass(frozen=True)
class CheckpointedTransfer:
    setting: str
    seed: int
    job: TransferJob
    every: int


def run_checkpointed(task: CheckpointedTransfer) -> tuple[str, int, TransferResult, list[dict]]:
    """One cluster's GAIL; D on its transitions every ``every`` steps and at the end."""
    job = task.job
    warm_up()

    def score(_model, disc) -> dict:
        return {"logits": disc.logit_policy(job.s, job.s_next)}

    result = train_gail(job.env.make, job.s, job.s_next, None, job.gail, job.steps, job.seed,
                        evaluator=score, eval_every=task.every, demo_terminal=job.terminal)
    final = result.curve[-1]["logits"]
    return (task.setting, task.seed,
            TransferResult(job.method, job.cluster, final, result.env_steps, result.seconds),
            result.curve)


@dataclass(frozen=True)
class TimedImitate:
    setting: str
    seed: int
    job: ImitateJob
    final_episodes: int
    final_seed: int


def run_timed_imitate(task: TimedImitate) -> tuple[str, int, list[dict], float]:
    """The final GAIL with its learning curve, then the evaluate stage's episodes."""
    warm_up()
    result = run_imitate_job(task.job)
    final = evaluate_policy(task.job.out_path, task.job.env.make, task.final_episodes,
                            task.final_seed).summary()["success_rate"]
    return task.setting, task.seed, result.curve, float(final)


def first_reaching(points: list[tuple[int, float, float]], target: float
                   ) -> tuple[int, float, bool]:
    """(steps, seconds, reached) at the first point whose quality is >= target; the last
    point (the whole budget) if none is."""
    for steps, seconds, quality in points:
        if quality >= target:
            return steps, seconds, True
    steps, seconds, _ = points[-1]
    return steps, seconds, False


def transfer_points(demos, labels: np.ndarray, score: str, runs: list[tuple]
                    ) -> list[tuple[int, float, float]]:
    """(env steps, seconds, ROC-AUC) per checkpoint, summed over one seed's clusters."""
    n = min(len(curve) for _, curve in runs)
    points = []
    for i in range(n):
        results = [dataclasses.replace(res, logits=curve[i]["logits"]) for res, curve in runs]
        weights = clustered_weights(demos, labels, results, score)
        auc = weight_quality(demos, weights)["roc_auc"]
        points.append((sum(c[i]["step"] for _, c in runs),
                       sum(c[i]["seconds"] for _, c in runs), auc))
    return points


def spread(values: list[float]) -> str:
    return f"{np.mean(values):.4g} ({min(values):.4g}-{max(values):.4g})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--every", type=int, default=8192,
                        help="transfer checkpoint every this many env steps per cluster")
    parser.add_argument("--eval-every", type=int, default=65_536)
    parser.add_argument("--eval-episodes", type=int, default=100)
    parser.add_argument("--only", choices=["today", "new"], help="run one setting alone")
    parser.add_argument("--csv", type=Path, help="write one row per setting and seed")
    parser.add_argument("-S", dest="overrides", action="append", default=[],
                        help="a setting of the new side, as `dvc exp run -S` takes it "
                             "(default: conf/ as committed)")
    args = parser.parse_args()

    params = compose(args.overrides)
    if params["scenario"] != "driving":
        sys.exit("time_to_quality: the composed settings must be the Driving scenario")
    demos_path = REPO / "data/demos/demos.parquet"
    assign_path = REPO / "data/clusters/assignments.parquet"
    if not assign_path.exists():
        sys.exit("time_to_quality: no clusters; run `dvc repro cluster` first")
    demos = read_demos(demos_path)
    labels = read_assignments(assign_path).labels_for(demos.traj_id)
    env: TargetEnv = target_env(params)
    score = params["transfer"].get("score", "transition")
    terminal = demos.terminal_transitions(env.max_episode_steps)
    chosen = [s for s in settings(params) if args.only in (None, s.name)]
    executor = Executor(n_workers=args.workers)
    seeds = list(range(args.seeds))
    scratch = Path(tempfile.mkdtemp(prefix="oodil-ttq-"))  # the final policies; removed at exit
    atexit.register(shutil.rmtree, scratch, ignore_errors=True)

    tasks = [CheckpointedTransfer(s.name, seed, job, args.every)
             for seed in seeds for s in chosen
             for job in transfer_jobs(demos, "ours", labels, env, PPOGAIL(s.transfer_gail),
                                      s.transfer_steps,
                                      seed, scratch / s.name / str(seed))]
    print(f"time_to_quality: {len(tasks)} transfer jobs on {executor.describe()}", flush=True)
    by_run: dict[tuple[str, int], list] = {}
    for done, (name, seed, res, curve) in enumerate(run_jobs(run_checkpointed, tasks,
                                                              executor), 1):
        by_run.setdefault((name, seed), []).append((res, curve))
        print(f"time_to_quality: transfer {done}/{len(tasks)} done ({name}, seed {seed}, "
              f"cluster {res.cluster}, {res.seconds:.0f} s)", flush=True)

    rows: dict[tuple[str, int], dict] = {}
    imitate_tasks = []
    for s in chosen:
        for seed in seeds:
            runs = sorted(by_run[(s.name, seed)], key=lambda r: r[0].cluster)
            points = transfer_points(demos, labels, score, runs)
            steps, seconds, reached = first_reaching(points, AUC_TARGET)
            rows[(s.name, seed)] = {"setting": s.name, "seed": seed,
                                    "transfer_steps_to_auc": steps,
                                    "transfer_core_s_to_auc": round(seconds, 1),
                                    "auc_reached": reached, "final_auc": points[-1][2],
                                    "transfer_core_s": round(points[-1][1], 1)}
            final = clustered_weights(demos, labels, [r for r, _ in runs], score)
            s_, s_next, w = aligned_transitions(demos, final)
            imitate_tasks.append(TimedImitate(s.name, seed, ImitateJob(
                "ours", seed, s_, s_next, w, env, PPOGAIL(s.imitate_gail),
                s.imitate_steps, args.eval_every, args.eval_episodes,
                int(params["imitate"]["eval_seed"]),
                str(scratch / s.name / f"policy_{seed}.zip"), terminal=terminal),
                int(params["evaluate"]["episodes"]), int(params["evaluate"]["seed"])))
    print(f"time_to_quality: {len(imitate_tasks)} final GAIL jobs", flush=True)
    for name, seed, curve, final_success in run_jobs(run_timed_imitate, imitate_tasks,
                                                     executor):
        points = [(r["step"], r["seconds"], r["success_rate"]) for r in curve]
        steps, seconds, reached = first_reaching(points, SUCCESS_TARGET)
        rows[(name, seed)].update({"imitate_steps_to_success": steps,
                                   "imitate_s_to_success": round(seconds, 1),
                                   "success_reached": reached,
                                   "final_success": final_success,
                                   "imitate_s": round(points[-1][1], 1)})

    table = []
    for s in chosen:
        per_seed = [rows[(s.name, seed)] for seed in seeds]
        table.append({"setting": s.name, "seeds": len(per_seed),
                      **{k: spread([r[k] for r in per_seed]) for k in
                         ("transfer_steps_to_auc", "transfer_core_s_to_auc", "final_auc",
                          "imitate_steps_to_success", "imitate_s_to_success",
                          "final_success")},
                      "reached (auc, success)": f"{sum(r['auc_reached'] for r in per_seed)}, "
                                                f"{sum(r['success_reached'] for r in per_seed)}"
                                                f" of {len(per_seed)}"})
    print(format_table(table))
    if len(chosen) == 2:
        ratio = {}
        for key in ("transfer_steps_to_auc", "transfer_core_s_to_auc",
                    "imitate_steps_to_success", "imitate_s_to_success"):
            today = np.mean([rows[("today", seed)][key] for seed in seeds])
            new = np.mean([rows[("new", seed)][key] for seed in seeds])
            ratio[key] = f"{today / new:.2f}x"
        print("today / new (mean over seeds; > 1 means the new settings are faster):")
        print(format_table([ratio]))
    if args.csv:
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        with open(args.csv, "w", newline="") as f:
            fields = list(next(iter(rows.values())))
            writer = csv.DictWriter(f, fields)
            writer.writeheader()
            writer.writerows(rows.values())


if __name__ == "__main__":
    main()
