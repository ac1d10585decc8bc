"""Run the default pipeline from scratch in a temporary copy and print its cost per stage.

    python benchmarks/pipeline.py [--keep DIR] [-S key=value ...]

One ``dvc repro``, as a user runs it, timed from its own output: a stage's wall-clock runs from
DVC's "Running stage" line to the next stage's (a foreach stage's items count as one stage),
so it holds DVC's bookkeeping of that stage too; DVC's start before the first stage and its
end after the last are their own row. For each stage: wall-clock and its share of the total,
the stage's own work (its ``<stage>_timing.json``, where it writes one) and the rest (Python
start-up, imports and DVC), environment steps, steps/s, and peak memory of the whole process
tree (sampled every 0.2 s with psutil, workers included). The raw speed of the vectorised
target env is measured in the same run, so the ratio of GAIL training to raw simulation speed
can be read off directly.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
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


RUNNING = re.compile(r"Running stage '([^'@]+)")


@dataclass
class StageClock:
    """When each stage began (from DVC's output) and the peak memory seen while it ran."""
    starts: dict[str, float] = field(default_factory=dict)
    peaks: dict[str, int] = field(default_factory=dict)
    current: str = "dvc"

    def line(self, text: str, now: float) -> None:
        match = RUNNING.search(text)
        if match and match.group(1) not in self.starts:
            self.current = match.group(1)
            self.starts[self.current] = now

    def memory(self, rss: int) -> None:
        self.peaks[self.current] = max(self.peaks.get(self.current, 0), rss)


def run_repro(cwd: Path, log: Path) -> tuple[StageClock, float, int]:
    """``dvc repro`` in ``cwd`` (its output to ``log``): the stage clock, the total seconds
    and the exit status."""
    # Stages run `python ...`: make that this interpreter, as with an activated environment.
    env = {**os.environ, "PYTHONUNBUFFERED": "1",
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    dvc = str(Path(sys.executable).with_name("dvc"))
    clock = StageClock()
    start = time.perf_counter()
    proc = subprocess.Popen([dvc, "repro"], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, env=env, text=True, bufsize=1)
    ps = psutil.Process(proc.pid)
    done = threading.Event()

    def sample() -> None:
        while not done.is_set():
            with contextlib.suppress(psutil.Error):
                clock.memory(tree_rss(ps))
            time.sleep(0.2)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    with open(log, "w") as out:
        assert proc.stdout is not None
        for text in proc.stdout:
            clock.line(text, time.perf_counter() - start)
            out.write(text)
    proc.wait()
    done.set()
    sampler.join()
    total = time.perf_counter() - start
    if proc.returncode != 0:
        print(log.read_text()[-3000:], file=sys.stderr)
    return clock, total, proc.returncode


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

    clock, total, rc = run_repro(work, work / "repro.log")
    if rc != 0:
        print(f"dvc repro failed (exit {rc}); directory kept: {work}")
        sys.exit(1)
    missing = [s for s in STAGES if s not in clock.starts]
    if missing:
        print(f"dvc repro ran no stage {', '.join(missing)} (see {work / 'repro.log'})")
        sys.exit(1)
    ends = [*(clock.starts[s] for s in STAGES[1:]), total]  # the last: until DVC exits
    rows = [{"stage": "dvc start", "wall_clock_s": round(clock.starts[STAGES[0]], 1),
             "its_work_s": "", "start_up_and_dvc_s": round(clock.starts[STAGES[0]], 1),
             "env_steps": 0, "steps_per_s": "",
             "peak_memory_MB": round(clock.peaks.get("dvc", 0) / 2**20)}]
    for stage, end in zip(STAGES, ends, strict=True):
        began = clock.starts[stage]
        seconds = end - began
        steps = env_steps(work, stage)
        timing = work / "data/metrics" / f"{stage}_timing.json"  # the stage's own work
        own = json.loads(timing.read_text())["wall_clock_s"] if timing.exists() else None
        rows.append({"stage": stage, "wall_clock_s": round(seconds, 1),
                     "its_work_s": "" if own is None else round(own, 1),
                     "start_up_and_dvc_s": "" if own is None else round(seconds - own, 1),
                     "env_steps": steps,
                     "steps_per_s": round(steps / seconds) if steps else "",
                     "peak_memory_MB": round(clock.peaks.get(stage, 0) / 2**20)})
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
