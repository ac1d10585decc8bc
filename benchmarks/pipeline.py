"""Run the default pipeline from scratch in a temporary copy and print its cost per stage.

    python benchmarks/pipeline.py [--keep DIR] [-S key=value ...]

For each stage (run with ``dvc repro --single-item <stage>`` one after the other): wall-clock
and its share of the total, the stage's own work (its ``<stage>_timing.json``, where it writes
one) and the rest (Python start-up, imports and DVC's own bookkeeping), environment steps,
steps/s, and peak memory of the whole process tree (sampled every 0.2 s with psutil, workers
included). The raw speed of the vectorised target env is
measured in the same run, so the ratio of GAIL training to raw simulation speed can be read
off directly.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil
import yaml

REPO = Path(__file__).resolve().parents[1]
STAGES = ("check", "experts", "demos", "cluster", "transfer", "imitate", "evaluate")
sys.path.insert(0, str(REPO))


def tree_rss(proc: psutil.Process) -> int:
    total = 0
    for p in [proc, *proc.children(recursive=True)]:
        with contextlib.suppress(psutil.Error):
            total += p.memory_info().rss
    return total


def run_measured(cmd: list[str], cwd: Path, log: Path) -> tuple[float, int, int]:
    # Stages run `python ...`: make that this interpreter, as with an activated environment.
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}"
                                 f"{os.environ.get('PATH', '')}"}
    start = time.perf_counter()
    with open(log, "w") as out:
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, env=env)
        ps = psutil.Process(proc.pid)
        peak = 0
        while proc.poll() is None:
            with contextlib.suppress(psutil.Error):
                peak = max(peak, tree_rss(ps))
            time.sleep(0.2)
    if proc.returncode != 0:
        print(log.read_text()[-3000:], file=sys.stderr)
    return time.perf_counter() - start, peak, proc.returncode


def copy_repo(dst: Path) -> None:
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True,
                           check=True).stdout.split()
    for f in files:
        (dst / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / f, dst / f)
    subprocess.run(["git", "init", "-q"], cwd=dst, check=True)
    (dst / "dvc.lock").unlink(missing_ok=True)


def env_steps(workdir: Path, stage: str) -> int:
    if stage == "demos":
        return json.loads((workdir / "data/demos/sources.json").read_text())["steps"]
    if stage in ("transfer", "imitate"):
        sub = "transfer" if stage == "transfer" else "policy"
        return json.loads((workdir / f"data/models/{sub}/cost.json").read_text())["env_steps"]
    if stage == "evaluate":
        m = json.loads((workdir / "data/metrics/evaluate.json").read_text())
        lengths = [s["episode_length_mean"] * s["episodes"] for r in m["methods"].values()
                   for s in r["per_seed"]]
        return int(sum(lengths))
    return 0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--keep", type=Path, help="run in this directory and keep it")
    parser.add_argument("-S", dest="overrides", action="append", default=[],
                        help="a setting key=value or a conf group (driving_pool=mixed), as dvc "
                             "exp run -S takes them")
    args = parser.parse_args()
    from oodil.envs import DrivingVectorEnv
    from oodil.reporting.tables import format_table

    work = args.keep or Path(tempfile.mkdtemp(prefix="oodil-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    copy_repo(work)
    if args.overrides:  # composed from conf/ as `dvc exp run -S` does (groups too)
        from oodil.config.compose import compose, dump

        (work / "params.yaml").write_text(dump(compose(args.overrides)))
    params = yaml.safe_load((work / "params.yaml").read_text())

    env = DrivingVectorEnv(params["gail"]["n_envs"], max_episode_steps=700)
    env.reset(seed=0)
    rng_actions = [env.action_space.sample() for _ in range(64)]
    start, n = time.perf_counter(), 0
    while time.perf_counter() - start < 2.0:
        for a in rng_actions:
            env.step(a)
        n += 64 * env.num_envs
    raw = n / (time.perf_counter() - start)

    rows = []
    dvc = str(Path(sys.executable).with_name("dvc"))
    total = 0.0
    for stage in STAGES:
        seconds, peak, rc = run_measured([dvc, "repro", "--single-item", stage], work,
                                         work / f"{stage}.log")
        if rc != 0:
            print(f"stage {stage} failed (exit {rc}); directory kept: {work}")
            sys.exit(1)
        total += seconds
        steps = env_steps(work, stage)
        timing = work / "data/metrics" / f"{stage}_timing.json"  # the stage's own work
        own = json.loads(timing.read_text())["wall_clock_s"] if timing.exists() else None
        rows.append({"stage": stage, "wall_clock_s": round(seconds, 1),
                     "its_work_s": "" if own is None else round(own, 1),
                     "start_up_and_dvc_s": "" if own is None else round(seconds - own, 1),
                     "env_steps": steps,
                     "steps_per_s": round(steps / seconds) if steps else "",
                     "peak_memory_MB": round(peak / 2**20)})
    for row in rows:
        row["share"] = f"{100 * row['wall_clock_s'] / total:.0f} %"
    work_s = sum(r["its_work_s"] for r in rows if r["its_work_s"] != "")
    rows.append({"stage": "total", "wall_clock_s": round(total, 1),
                 "its_work_s": round(work_s, 1), "start_up_and_dvc_s": round(total - work_s, 1),
                 "env_steps": "",
                 "steps_per_s": "", "peak_memory_MB": max(r["peak_memory_MB"] for r in rows),
                 "share": "100 %"})
    print(f"raw DrivingVectorEnv (N = {params['gail']['n_envs']}, one process): "
          f"{raw:.0f} steps/s")
    print(format_table(rows))
    metrics = json.loads((work / "data/metrics/evaluate.json").read_text())
    transfer = json.loads((work / "data/metrics/transfer.json").read_text())
    print(format_table([{"method": m, "return": f"{r['return_mean']:.1f} ± {r['return_std']:.1f}",
                         "success": f"{r['success_rate']:.3f} ± {r['success_std']:.3f}",
                         "roc_auc": transfer[m].get("roc_auc")}
                        for m, r in metrics["methods"].items()]))
    print(f"outputs in {work}")


if __name__ == "__main__":
    main()
