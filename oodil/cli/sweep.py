"""`oodil sweep`: a grid of scenario x composition x seed (x method), one pipeline run per cell.

The multi-machine counterpart of ``dvc exp run --queue`` (which is single-host): each run is
one job of the executor (a Ray task by default), so a Ray cluster spreads the grid over its
machines. A run is the pipeline's own stage scripts (experts, demos, cluster, transfer,
imitate, evaluate) in a scratch folder, on the run's params.yaml; its metrics, learning curves
and stage logs come back to ``<out>/<run>/`` in the layout ``oodil report`` reads. A run is
finished when its ``run.json`` exists, written last; re-running the sweep skips finished runs,
so a failed, killed or interrupted run is the only one done again, and it resumes: its work
is kept in ``<out>/.partial/<run>/`` until it finishes, so the stages it finished are skipped
and the stage it was in restores its finished jobs (the job cache), as long as its params.yaml,
the oodil sources and the experts it copied are the same (else it starts over).

Each run is a whole replicate: ``seed`` seeds the demonstrations, clustering and transfer as
well as the final policy (``imitate.seeds: [seed]``), so the spread over a sweep's seeds is the
spread of the method, not only of its last stage. A run holds every method of the grid, which
share its pool and clusters; ``split_methods: true`` makes one run per method instead (the
same pool and clusters, computed once per run, spread over more machines), a seed's runs one
after another, so every seed finished is a whole replicate.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from oodil import scenarios
from oodil.config.compose import CONF_DIR, check_no_env, compose, dump
from oodil.config.settings import Executor, ExpertConfig, ParamsError
from oodil.data.atomic import atomic_path
from oodil.data.digest import content_sha256
from oodil.data.limits import read_yaml_file
from oodil.reporting.tables import PARTIAL, RUN
from oodil.runtime.job_cache import code_digest
from oodil.runtime.jobs import DeclaresFiles
from oodil.runtime.machine import cpu_description
from oodil.runtime.parallel import run_jobs_settled
from oodil.scenarios.saved_experts import check_experts
from oodil.weighting.registry import check_methods, check_params

PIPELINE = ("demos", "cluster", "transfer", "imitate", "evaluate")  # after experts@<source>
PROGRESS = "progress.json"  # in an unfinished run's work: what it is for, and the stages done


class RunFailed(RuntimeError):
    """One run's stage exited non-zero; the message carries the end of its log."""


@dataclass(frozen=True)
class SweepRun(DeclaresFiles):
    INPUTS = ("experts_dir",)
    OUTPUT = ("out_dir", "folder")
    name: str
    params: dict  # this run's params.yaml
    out_dir: str  # <sweep>/<name>: its metrics, curves and logs
    experts_dir: str | None = None  # trained experts to reuse (their stages are skipped)


@dataclass(frozen=True)
class Grid:
    """A sweep file: which runs, and the overrides every run shares."""

    scenario: str
    compositions: dict[str, list[str]]  # name -> Hydra overrides setting the pool
    methods: list[str]
    seeds: list[int]
    overrides: list[str]  # applied to every run (budgets, ...)
    experts: str | None = None  # trained experts to reuse, e.g. experts/hopper (checked)
    split_methods: bool = False  # one run per method instead of one holding them all
    allow_env: bool = False  # overrides may read environment variables (${oc.env:...})

    @classmethod
    def load(cls, path: str | os.PathLike) -> Grid:
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"no sweep file {path}")
        try:
            spec = read_yaml_file(path) or {}
        except yaml.YAMLError as exc:
            raise ParamsError(f"{path} is not valid YAML: {exc}") from exc
        if not isinstance(spec, dict):
            raise ParamsError(f"{path} must hold a mapping (scenario, compositions, ...)")
        unknown = set(spec) - {"scenario", "compositions", "methods", "seeds", "overrides",
                               "experts", "split_methods", "allow_env"}
        if unknown:
            raise ParamsError(f"{path}: unknown key(s) {', '.join(sorted(unknown))}")
        comps = spec.get("compositions") or {"default": []}
        if not isinstance(comps, dict) or not all(isinstance(v, list | type(None))
                                                  for v in comps.values()):
            raise ParamsError(f"{path}: compositions maps a name to a list of overrides")
        methods = [str(m) for m in spec.get("methods") or ["ours"]]
        check_methods(methods)
        allow_env = spec.get("allow_env", False)
        if not isinstance(allow_env, bool):
            raise ParamsError(f"{path}: allow_env is true or false, got {allow_env!r}")
        if not allow_env:
            check_no_env([str(o) for v in comps.values() for o in v or []]
                         + [str(o) for o in spec.get("overrides") or []], f"{path}: override")
        return cls(scenario=str(spec.get("scenario", "driving")),
                   compositions={str(k): [str(o) for o in v or []] for k, v in comps.items()},
                   methods=methods, seeds=[int(s) for s in spec.get("seeds") or [0]],
                   overrides=[str(o) for o in spec.get("overrides") or []],
                   experts=spec.get("experts"),
                   split_methods=bool(spec.get("split_methods", False)), allow_env=allow_env)

    def runs(self, out_dir: str | os.PathLike, conf_dir: str | os.PathLike = CONF_DIR,
             workers_per_run: int = 1) -> list[SweepRun]:
        out = Path(out_dir)
        runs = []
        groups = ([[m] for m in self.methods] if self.split_methods else [self.methods])
        for comp, comp_overrides in self.compositions.items():
            for seed in self.seeds:
                for methods in groups:
                    part = f"_{methods[0]}" if self.split_methods else ""
                    name = _slug(f"{self.scenario}_{comp}{part}_seed{seed}")
                    params = compose([f"scenario={self.scenario}", *self.overrides,
                                      *comp_overrides, f"methods=[{','.join(methods)}]",
                                      f"seed={seed}", f"imitate.seeds=[{seed}]"],
                                     conf_dir=conf_dir, allow_env=self.allow_env)
                    params["n_workers"] = workers_per_run  # the cores its job reserves
                    params["executor"] = {"kind": "local", "address": None, "cpus_per_job": 1}
                    check_params(params)  # every run's settings, before any run starts
                    if self.experts:
                        check_experts(self.experts, scenarios.build(params),
                                      ExpertConfig.from_params(params["experts"]))
                    runs.append(SweepRun(name, params, str(out / name),
                                         str(Path(self.experts).resolve())
                                         if self.experts else None))
        return runs


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "-", text)


def is_finished(run: SweepRun) -> bool:
    return (Path(run.out_dir) / RUN).exists()


def stage_dir() -> Path:
    """The pipeline's stage scripts, beside the oodil package this process imports."""
    stages = Path(__file__).resolve().parents[2] / "stages"
    if not stages.is_dir():
        raise FileNotFoundError(f"oodil sweep runs the pipeline's stage scripts, and there are "
                                f"none at {stages}: use oodil from a checkout (pip install -e)")
    return stages


def _die_with_parent() -> None:
    """In the stage's process: end it if the run's worker dies (Linux), so a killed run leaves
    no stage running on behind it."""
    import ctypes
    import signal

    with contextlib.suppress(OSError):
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def _run_stage(script: Path, args: list[str], cwd: Path, log: Path, threads: int) -> float:
    """One stage script; its torch/OpenMP threads capped at the cores the run reserves (runs
    side by side would otherwise each start one thread per core of the machine)."""
    env = dict(os.environ)
    root = str(script.parents[1])
    env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [env.get("PYTHONPATH")])])
    env["OMP_NUM_THREADS"] = str(threads)
    start = time.perf_counter()
    with open(log, "w") as f:
        rc = subprocess.run([sys.executable, str(script), *args], cwd=cwd, env=env,
                            stdout=f, stderr=subprocess.STDOUT,
                            preexec_fn=_die_with_parent if sys.platform == "linux" else None
                            ).returncode
    if rc != 0:
        tail = "".join(log.read_text().splitlines(keepends=True)[-15:])
        raise RunFailed(f"stage {script.stem} {' '.join(args)} exited {rc}:\n{tail}")
    return time.perf_counter() - start


def scratch_folder(run: SweepRun) -> Path:
    """Where the run works until it finishes: beside its results, so an interrupted sweep (a
    killed worker, the session's end) resumes it where it was."""
    out = Path(run.out_dir)
    return out.parent / PARTIAL / out.name


def work_stamp(run: SweepRun) -> dict:
    """What an unfinished run's work was computed from: its params.yaml, the oodil sources and
    stage scripts, and the experts it copied. Work of another stamp is not resumed."""
    return {"params": dump(run.params), "code": code_digest(),
            "experts": content_sha256(run.experts_dir) if run.experts_dir else None}


def claim(work: Path) -> None:
    """Make ``work`` this process's: refused while another live process on this machine holds
    it (the same sweep started twice); a dead holder's claim is taken over."""
    from oodil.data.atomic import process_alive

    owner = work / "owner"
    if owner.is_file():
        host, _, pid = owner.read_text().strip().rpartition(" ")
        if (host == os.uname().nodename and pid.isdigit() and int(pid) != os.getpid()
                and process_alive(int(pid))):
            raise RunFailed(f"{work} is being run by process {pid} on this machine")
    owner.write_text(f"{os.uname().nodename} {os.getpid()}\n")


def resume_or_start(run: SweepRun, work: Path, stamp: dict) -> dict:
    """The stages of ``work`` already done (name -> seconds) when its stamp is ``stamp``; else
    the folder (a sweep's, by its owner or progress file; any other is refused) is emptied
    and nothing is done."""
    if work.exists():
        if not ((work / "owner").is_file() or (work / PROGRESS).is_file()):
            raise RunFailed(f"{work} exists but no sweep made it (no owner or {PROGRESS} "
                            f"file in it): it is left alone; move it away")
        claim(work)  # a live sweep's work is neither resumed nor removed under it
        try:
            kept = json.loads((work / PROGRESS).read_text())
        except (OSError, ValueError):
            kept = {}
        if isinstance(kept, dict) and kept.get("stamp") == stamp:
            return dict(kept.get("done", {}))
        shutil.rmtree(work)
    work.mkdir(parents=True)
    claim(work)
    (work / "params.yaml").write_text(stamp["params"])
    if run.experts_dir:
        shutil.copytree(run.experts_dir, work / "data/models/experts")
    save_progress(work, stamp, {})
    return {}


def save_progress(work: Path, stamp: dict, done: dict) -> None:
    with atomic_path(work / PROGRESS) as tmp:
        tmp.write_text(json.dumps({"stamp": stamp, "done": done}, indent=1) + "\n")


def run_sweep_job(run: SweepRun) -> dict:
    """The whole pipeline for one run in its scratch folder (``scratch_folder``), skipping the
    stages an interrupted attempt finished; its results land in ``out_dir``, and the scratch
    folder is removed once they have."""
    stages = stage_dir()
    work = scratch_folder(run)
    start = time.perf_counter()
    stamp = work_stamp(run)
    done = resume_or_start(run, work, stamp)
    resumed = list(done)
    logs = work / "data" / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    threads = int(run.params["n_workers"])
    steps = [] if run.experts_dir else [("experts.py", [source], f"experts@{source}")
                                        for source in run.params["source_names"]]
    steps += [(f"{stage}.py", [], stage) for stage in PIPELINE]
    try:
        for script, args, name in steps:
            if name in done:
                continue
            done[name] = round(_run_stage(stages / script, args, work, logs / f"{name}.log",
                                          threads), 2)
            save_progress(work, stamp, done)
        with atomic_path(run.out_dir) as out:
            out.mkdir()
            shutil.copy(work / "params.yaml", out / "params.yaml")
            for part in ("metrics", "plots", "logs"):
                if (work / "data" / part).exists():
                    shutil.copytree(work / "data" / part, out / part)
    except BaseException:  # the failed run's stage logs also go where the message points
        if logs.is_dir():
            shutil.copytree(logs, Path(run.out_dir) / "logs", dirs_exist_ok=True)
        raise
    shutil.rmtree(work, ignore_errors=True)
    with contextlib.suppress(OSError):
        work.parent.rmdir()  # .partial/ once no run is unfinished
    seconds = time.perf_counter() - start + sum(done[s] for s in resumed)
    # the whole is never less than its rounded parts
    seconds = max(seconds, sum(done.values()))
    return {"name": run.name, "seconds": round(seconds, 2), "stage_seconds": done,
            **({"resumed": resumed} if resumed else {}), "host": os.uname().nodename,
            "cpu": cpu_description(),
            "code": hashlib.sha256(stamp["code"].encode()).hexdigest()[:16]}


def mark_finished(run: SweepRun, result: dict) -> None:
    with atomic_path(Path(run.out_dir) / RUN) as tmp:
        tmp.write_text(json.dumps(result, indent=2) + "\n")


def record_failures(out_dir: Path, failures: dict[str, str]) -> Path:
    """``failed.json``: which runs failed this time and why (rewritten by every sweep)."""
    path = out_dir / "failed.json"
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(failures, indent=2) + "\n")
    return path


def _echo(line: str) -> None:
    print(line, flush=True)


def sweep(grid: Grid, out_dir: str | os.PathLike, executor: Executor, redo: bool = False,
          echo=_echo) -> tuple[list[SweepRun], dict[str, str]]:
    """Run every unfinished run of ``grid``; returns (runs done now, failures by name)."""
    out = Path(out_dir)
    runs = grid.runs(out, workers_per_run=max(1, int(executor.cpus_per_job)))
    todo = [r for r in runs if redo or not is_finished(r)]
    echo(f"sweep: {len(runs)} runs, {len(runs) - len(todo)} finished before, {len(todo)} to "
         f"run on {executor.describe()} -> {out}/")
    out.mkdir(parents=True, exist_ok=True)
    failures: dict[str, str] = {}
    done: list[SweepRun] = []
    for i, (run, outcome) in enumerate(run_jobs_settled(run_sweep_job, todo, executor), 1):
        if isinstance(outcome, BaseException):
            failures[run.name] = f"{type(outcome).__name__}: {outcome}"
            echo(f"[{i}/{len(todo)}] {run.name} FAILED: {failures[run.name]}")
            continue
        mark_finished(run, outcome)
        done.append(run)
        echo(f"[{i}/{len(todo)}] {run.name} finished in {outcome['seconds']:.0f} s "
             f"on {outcome['host']}{_headline(run)}")
    record_failures(out, failures)
    return done, failures


def _headline(run: SweepRun) -> str:
    path = Path(run.out_dir) / "metrics" / "evaluate.json"
    try:
        methods = json.loads(path.read_text())["methods"]
    except (OSError, ValueError, KeyError):
        return ""
    return "".join(f", {m} return {v['return_mean']:.1f}" for m, v in methods.items())
