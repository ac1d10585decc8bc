"""Transfer with K = 4 clusters on 1 and on 2 workers, with both executors, in one run.

    python benchmarks/executor_scaling.py [--steps 300000] [--keep DIR]

Builds Driving demonstrations and a 4-cluster k-means clustering once (in a temporary folder),
then runs the transfer stage (methods: ours) four times on the same inputs: local pool with 1 and 2
workers, Ray with 1 and 2 CPUs (a local Ray started by the stage). Prints wall-clock, steps/s,
the speed-up of 2 workers over 1 for each executor, and whether the four weight files agree.
Run it on an otherwise idle machine: the point is how the cores are used.
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from oodil.config.compose import compose, dump  # noqa: E402


def stage(work: Path, name: str) -> float:
    start = time.perf_counter()
    run = subprocess.run([sys.executable, str(REPO / "stages" / f"{name}.py")], cwd=work,
                         capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"stage {name} failed:\n{run.stdout[-2000:]}\n{run.stderr[-3000:]}")
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300_000, help="GAIL steps per cluster")
    ap.add_argument("--keep", default=None, help="work here and keep it (default: a temp dir)")
    args = ap.parse_args()
    work = Path(args.keep or tempfile.mkdtemp(prefix="oodil-executor-"))
    work.mkdir(parents=True, exist_ok=True)
    # k-means keeps all 4 clusters non-empty (the contrastive clustering may empty one), so the
    # transfer stage has exactly 4 equal jobs; the clustering itself is not what is timed here
    params = compose(["methods=[ours]", "cluster.method=kmeans", "cluster.n_clusters=4",
                      f"transfer.steps={args.steps}"])
    (work / "params.yaml").write_text(dump(params))
    for source in params["source_names"]:
        run = subprocess.run([sys.executable, str(REPO / "stages/experts.py"), source],
                             cwd=work, capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(run.stderr)
    stage(work, "demos")
    stage(work, "cluster")
    import pyarrow.parquet as pq

    clusters = sorted(set(pq.read_table(work / "data/clusters/assignments.parquet")
                          .column("cluster").to_pylist()))
    print(f"{len(clusters)} non-empty clusters {clusters}, {args.steps} GAIL steps each; "
          f"inputs in {work}")
    rows, digests = [], {}
    for kind in ("local", "ray"):
        for workers in (1, 2):
            params["n_workers"] = workers
            params["executor"] = {"kind": kind, "address": None, "cpus_per_job": 1}
            (work / "params.yaml").write_text(dump(params))
            seconds = stage(work, "transfer")
            cost = yaml.safe_load((work / "data/models/transfer/cost.json").read_text())
            digests[(kind, workers)] = hashlib.sha256(
                (work / "data/weights/ours.parquet").read_bytes()).hexdigest()[:12]
            timing = yaml.safe_load((work / "data/metrics/transfer_timing.json").read_text())
            job_s = sum(j["seconds"] for j in timing["jobs"]) / len(timing["jobs"])
            rows.append((kind, workers, seconds, cost["env_steps"], job_s))
            print(f"  {kind:5s} {workers} worker(s): {seconds:7.1f} s", flush=True)
    print()
    # mean job seconds: how long one cluster's GAIL takes; if it grows with 2 workers, the two
    # cores slow each other down (shared caches, memory bandwidth, a busy host), not the executor
    print("| executor | workers | stage wall-clock (s) | env steps | steps/s | mean job (s) | "
          "speed-up vs 1 |")
    print("|---|---|---|---|---|---|---|")
    for kind, workers, seconds, steps, job_s in rows:
        base = next(r[2] for r in rows if r[0] == kind and r[1] == 1)
        print(f"| {kind} | {workers} | {seconds:.1f} | {steps} | {steps / seconds:.0f} | "
              f"{job_s:.1f} | {base / seconds:.2f}x |")
    print(f"\nweights identical across all four runs: {len(set(digests.values())) == 1} "
          f"({', '.join(f'{k}/{w}: {d}' for (k, w), d in digests.items())})")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
