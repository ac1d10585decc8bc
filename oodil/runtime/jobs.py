"""What an executor needs to know about a job's files, declared by the job's own class.

A job is a frozen dataclass that any process can run. Its class names the fields holding the
files or folders it reads (``INPUTS``) and the one it writes to (``OUTPUT``: a folder field
such as ``out_dir``, or a file field such as ``out_path`` whose folder takes the job's files).
A job that declares neither reads and writes nothing an executor must ship.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any, ClassVar, Literal

OutputKind = Literal["folder", "file"]


class DeclaresFiles:
    """Mixin for job dataclasses: ``INPUTS`` and ``OUTPUT`` = (field, "folder" | "file")."""

    INPUTS: ClassVar[tuple[str, ...]] = ()
    OUTPUT: ClassVar[tuple[str, OutputKind] | None] = None


def input_paths(job: Any) -> dict[str, str]:
    """The files or folders ``job`` reads, by field (unset fields left out)."""
    return {name: str(getattr(job, name)) for name in getattr(type(job), "INPUTS", ())
            if getattr(job, name)}


def output_root(job: Any) -> Path | None:
    """The folder ``job``'s files go to; None where it writes nothing."""
    output = getattr(type(job), "OUTPUT", None)
    if output is None:
        return None
    name, kind = output
    path = Path(getattr(job, name))
    return path if kind == "folder" else path.parent


def relocated(job: Any, inputs: dict[str, str], out_root: Path) -> Any:
    """The same job reading ``inputs`` (by field) and writing under ``out_root``."""
    changes = dict(inputs)
    output = getattr(type(job), "OUTPUT", None)
    if output is not None:
        name, kind = output
        changes[name] = (str(out_root) if kind == "folder"
                         else str(out_root / Path(getattr(job, name)).name))
    return dataclasses.replace(job, **changes) if changes else job


def cost_entry(result: Any) -> dict:
    """One row of a stage's cost.json: the method, the job's part of it (its cluster, group or
    seed: ``result.part``) and its env steps. No timings: later stages read cost.json."""
    return {"method": result.method, **result.part, "env_steps": result.env_steps}


def timing_entry(result: Any) -> dict:
    """One row of a stage's timing file (``paths.timing_file``, which no stage reads)."""
    return {"method": result.method, **result.part, "seconds": round(result.seconds, 2)}


def cost_and_timing(results: list, executor: Any, seconds: float) -> tuple[dict, dict]:
    """A stage's cost.json (env steps, jobs in a fixed order) and its timing file."""
    cost = {"env_steps": sum(r.env_steps for r in results),
            "jobs": sorted((cost_entry(r) for r in results), key=json.dumps)}
    timing = {"wall_clock_s": round(seconds, 2), "workers": executor.n_workers,
              "executor": executor.kind, "jobs": [timing_entry(r) for r in results]}
    return cost, timing


def run_job(job: Any) -> Any:
    """``job.run()``: the one function a pool needs for jobs of any kind."""
    return job.run()
