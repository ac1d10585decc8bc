"""Kill a stage at random points and check that every rerun ends as an uninterrupted run does.

    python benchmarks/fault_injection.py [--kills 20] [--stage transfer] [--seed 0]
        [--steps 32768]

On a tiny Driving pool (demos and cluster run once), the stage first runs uninterrupted: its
outputs are the reference and its wall-clock T. Then, ``--kills`` times: the stage starts from
the same inputs, gets SIGKILL (its whole process group) at a uniform random point of [0.05, 0.8]
T, and is run again to the end. Prints, per kill, the jobs the rerun restored from
``.oodil/jobs/<stage>`` and the jobs it ran again, and whether its outputs are byte-identical to
the reference; then the totals.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]
OUTPUTS = {"transfer": ("data/weights", "data/models/transfer"),
           "imitate": ("data/models/policy", "data/plots/learning_curves")}
COST = {"transfer": "data/models/transfer/cost.json", "imitate": "data/models/policy/cost.json"}
BEFORE = {"transfer": ("demos", "cluster"), "imitate": ("demos", "cluster", "transfer")}


def tiny_params(steps: int) -> dict:
    params = yaml.safe_load((REPO / "params.yaml").read_text())
    params["demos"]["fraction"] = 0.002
    params["cluster"].update(hidden=32, batch_size=32, pretrain_iters=10, joint_iters=20,
                             n_clusters=6)
    params["transfer"].update(steps=steps, gail={})
    params["gail"].update(n_envs=8, n_steps=64, batch_size=256, n_epochs=1)
    params["imitate"].update(steps=4096, seeds=[0, 1], eval_every=0)
    params.update(n_workers=1, methods=["ours", "naive_gail"])
    return params


def stage(work: Path, name: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(REPO / "stages" / f"{name}.py"), *args],
                          cwd=work, capture_output=True, text=True)


def outputs(work: Path, name: str) -> dict:
    return {p.relative_to(work): p.read_bytes() for folder in OUTPUTS[name]
            for p in sorted((work / folder).rglob("*")) if p.is_file()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--kills", type=int, default=20)
    parser.add_argument("--stage", choices=list(OUTPUTS), default="transfer")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--steps", type=int, default=32_768,
                        help="transfer.steps per job: the jobs' share of the stage's time")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    root = Path(tempfile.mkdtemp(prefix="oodil-faults-"))
    try:
        base = root / "base"
        base.mkdir()
        params = tiny_params(args.steps)
        (base / "params.yaml").write_text(yaml.safe_dump(params))
        for source in params["source_names"]:  # the rule demonstrators' reports
            stage(base, "experts", source).check_returncode()
        for before in BEFORE[args.stage]:
            run = stage(base, before)
            if run.returncode:
                raise SystemExit(f"{before} failed:\n{run.stderr[-2000:]}")
        reference = root / "reference"
        shutil.copytree(base, reference)
        start = time.perf_counter()
        run = stage(reference, args.stage)
        wall = time.perf_counter() - start
        if run.returncode:
            raise SystemExit(f"{args.stage} failed:\n{run.stderr[-2000:]}")
        expected = outputs(reference, args.stage)
        jobs = len(json.loads((reference / COST[args.stage]).read_text())["jobs"])
        print(f"{args.stage} uninterrupted: {wall:.1f} s, {jobs} jobs, {len(expected)} output "
              f"files")
        rows = []
        for i in range(args.kills):
            work = root / f"kill_{i}"
            shutil.copytree(base, work)
            at = float(rng.uniform(0.05, 0.8)) * wall
            proc = subprocess.Popen([sys.executable, str(REPO / "stages" / f"{args.stage}.py")],
                                    cwd=work, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL, start_new_session=True)
            time.sleep(at)
            finished_first = proc.poll() is not None
            if not finished_first:
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            cache = work / ".oodil" / "jobs" / args.stage
            kept = len([p for p in cache.iterdir() if not p.name.startswith(".")]) \
                if cache.exists() else 0
            rerun = stage(work, args.stage)
            restored = next((int(line.split()[1]) for line in rerun.stdout.splitlines()
                             if "finished jobs restored" in line), 0)
            same = rerun.returncode == 0 and outputs(work, args.stage) == expected
            rows.append((at, finished_first, kept, restored, same))
            print(f"kill {i + 1:2d} at {at:5.1f} s: "
                  f"{'finished before the kill; ' if finished_first else ''}{kept} jobs kept, "
                  f"{restored} restored by the rerun, {jobs - restored} run again, outputs "
                  f"{'identical' if same else 'DIFFERENT'}", flush=True)
            shutil.rmtree(work, ignore_errors=True)
        killed = [r for r in rows if not r[1]]
        print(f"\n{len(killed)} kills mid-stage (of {len(rows)}); reruns with identical "
              f"outputs: {sum(r[4] for r in rows)} of {len(rows)}; jobs restored per kill: "
              f"mean {np.mean([r[3] for r in killed]) if killed else 0:.1f} of {jobs}; run "
              f"again per kill: mean {np.mean([jobs - r[3] for r in killed]) if killed else 0:.1f}")
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
