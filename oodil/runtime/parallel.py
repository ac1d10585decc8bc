"""Running independent training jobs: per-cluster GAILs, per-group baselines, seeds, sweep runs.

Two executors behind one call, ``run_jobs(fn, jobs, executor)``:

- ``local`` (the default): one process per job slot, one torch thread per process, so on a
  2-core laptop two jobs run at full speed side by side instead of fighting over threads.
  ``n_workers`` 1 runs the jobs in this process, in order (what most tests use).
- ``ray``: each job is a Ray task, on an existing cluster joined by address or on a local Ray
  started with ``n_workers`` CPUs. Ray is an optional extra (``pip install '.[ray]'``).

Jobs are frozen dataclasses. Their files travel with them, so a job that ran on another machine
leaves its outputs exactly where a local job would: a job's class declares where it writes and
what it reads (``oodil.runtime.jobs``); on a Ray worker the output is redirected to a scratch folder
whose files come back with the result and are written, each atomically, in the stage's own
output folder on this machine. The files a job reads are sent along when the worker cannot see
them.
"""

from __future__ import annotations

import multiprocessing
import os
import shutil
import tempfile
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import torch

from oodil.config.settings import Executor, ExecutorError
from oodil.data.extras import import_extra
from oodil.runtime.jobs import input_paths, output_root, relocated
from oodil.runtime.threads import one_torch_thread

if TYPE_CHECKING:
    from oodil.runtime.job_cache import JobCache

T = TypeVar("T")
R = TypeVar("R")



def _init_worker(parent: int) -> None:
    torch.set_num_threads(1)
    threading.Thread(target=_exit_with_parent, args=(parent,), daemon=True).start()


def _exit_with_parent(parent: int) -> None:
    """A worker whose stage was killed outright (SIGKILL, a closed terminal) would otherwise
    train on, orphaned, for the rest of its job: it ends within a second of its parent."""
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End a pool now: its queued jobs are dropped and its running ones killed. Leaving the
    ``with`` block instead waits for every job, so a stopped stage would run to the end."""
    # ProcessPoolExecutor has no public way to stop a running job; shutdown forgets the
    # processes, so they are read first
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        process.terminate()


def as_executor(executor: Executor | int) -> Executor:
    return executor if isinstance(executor, Executor) else Executor(n_workers=int(executor))


def run_jobs(fn: Callable[[T], R], jobs: Iterable[T], executor: Executor | int,
             cache: JobCache | None = None) -> Iterator[R]:
    """Yield ``fn(job)`` for every job, as each finishes (order not kept when parallel); the
    first job that fails raises, as a stage should. With a ``cache``, jobs it kept from an
    interrupted run are restored, not run, and every job that finishes is kept."""
    todo = []
    for job in jobs:
        kept = cache.restore(job) if cache is not None else None
        if kept is None:
            todo.append(job)
        else:
            yield kept
    for job, outcome in run_jobs_settled(fn, todo, executor):
        if isinstance(outcome, BaseException):
            raise outcome
        if cache is not None:
            cache.store(job, outcome)
        yield outcome


def run_jobs_settled(fn: Callable[[T], R], jobs: Iterable[T], executor: Executor | int
                     ) -> Iterator[tuple[T, R | BaseException]]:
    """Yield ``(job, result or the exception it failed with)`` for every job: a failed job
    (even a killed worker) does not stop the others. What ``oodil sweep`` needs."""
    jobs = list(jobs)
    ex = as_executor(executor)
    if ex.kind == "ray":
        yield from _ray_settled(fn, jobs, ex)
    elif ex.n_workers <= 1 or len(jobs) <= 1:
        with one_torch_thread():
            for job in jobs:
                try:
                    yield job, fn(job)
                except Exception as exc:
                    yield job, exc
    else:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=ex.processes(len(jobs)), mp_context=ctx,
                                 initializer=_init_worker, initargs=(os.getpid(),)) as pool:
            try:
                futures = {pool.submit(fn, job): job for job in jobs}
                for future in as_completed(futures):
                    exc = future.exception()
                    yield futures[future], (future.result() if exc is None else exc)
            except BaseException:  # SIGTERM (as SystemExit), Ctrl-C, a failed job, an early stop
                _stop_workers(pool)
                raise


# --- Ray -------------------------------------------------------------------------------------

RAY_CLUSTER_SWITCH = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"  # off: Ray binds to 127.0.0.1


def import_ray() -> Any:
    return import_extra("ray", "executor 'ray' needs Ray: pip install 'oodil[ray]' (or "
                               "pip install ray==2.60.0) on this machine and every node",
                        ExecutorError)


def start_ray(ex: Executor, code_root: Path | None = None) -> Any:
    """Join ``ex.address``, or start a local Ray with ``ex.n_workers`` CPUs (once a process),
    listening on the loopback address only.

    Joining a cluster ships this checkout's code (``code_root``) to the workers, so every node
    runs the same oodil as this one."""
    if not ex.address:  # Ray's own switch (read at import) for a node no other can join
        os.environ[RAY_CLUSTER_SWITCH] = "0"
    ray = import_ray()
    if not ex.address:
        from ray._private import ray_constants

        ray_constants.ENABLE_RAY_CLUSTER = False  # where Ray was imported before
    if ray.is_initialized():
        return ray
    quiet = {"include_dashboard": False, "configure_logging": False, "log_to_driver": True}
    if ex.address:
        runtime_env = None
        if code_root is not None:
            runtime_env = {"working_dir": str(code_root),
                           "excludes": [".git", ".venv", "data", ".dvc/cache", "*.zip"]}
        ray.init(address=ex.address, runtime_env=runtime_env, **quiet)
    else:
        ray.init(num_cpus=ex.n_workers, **quiet)
    return ray


def _files_under(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes()
            for p in sorted(root.rglob("*")) if p.is_file()}


def _pack_inputs(job: Any) -> dict[str, tuple[str, bool, dict[str, bytes]]]:
    """The files a job reads, by field: (original path, is a file, {relative name: bytes})."""
    packed = {}
    for name, path in input_paths(job).items():
        if Path(path).is_file():
            packed[name] = (str(path), True, {Path(path).name: Path(path).read_bytes()})
        elif Path(path).is_dir():
            packed[name] = (str(path), False, _files_under(Path(path)))
    return packed


def _on_worker(fn: Callable[[Any], Any], job: Any, inputs: dict, threads: int
               ) -> tuple[Any, dict[str, bytes]]:
    """Run one job in a Ray worker: inputs the worker cannot see are written to a scratch
    folder, outputs go to another, and the outputs come back as bytes."""
    torch.set_num_threads(max(1, threads))
    scratch = Path(tempfile.mkdtemp(prefix="oodil-job-"))
    try:
        changes: dict[str, str] = {}
        for name, (original, is_file, files) in inputs.items():
            if Path(original).exists():
                continue  # same machine or a shared file system
            where = scratch / "in" / name
            for rel, data in files.items():
                (where / rel).parent.mkdir(parents=True, exist_ok=True)
                (where / rel).write_bytes(data)
            changes[name] = str(where / Path(original).name) if is_file else str(where)
        out = scratch / "out"
        result = fn(relocated(job, changes, out))
        return result, (_files_under(out) if out.exists() else {})
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def land_outputs(job: Any, files: dict[str, bytes]) -> None:
    """Write a job's returned files where it would have written them itself, each atomically;
    every name a worker returns must be a relative path of safe names under the job's output
    folder (``oodil.data.names``), or nothing is written."""
    from oodil.data.atomic import atomic_path
    from oodil.data.names import check_path_names

    root = output_root(job)
    if root is None:
        if files:
            raise ExecutorError(f"a {type(job).__name__} declares no output folder, but its "
                                f"worker returned {len(files)} files")
        return
    for rel in files:
        if not isinstance(rel, str) or rel.startswith("/"):
            raise ExecutorError(f"a worker returned the output {rel!r}: not a relative path")
        check_path_names(rel.split("/"), "a worker's output path part")
    for rel, data in files.items():
        with atomic_path(root / rel) as tmp:
            tmp.write_bytes(data)


def _ray_settled(fn: Callable[[T], R], jobs: list[T], ex: Executor
                 ) -> Iterator[tuple[T, R | BaseException]]:
    if not jobs:
        return
    ray = start_ray(ex, code_root=Path(__file__).resolve().parents[2])
    task = ray.remote(num_cpus=ex.cpus_per_job, max_retries=0)(_on_worker)
    pending = {task.remote(fn, job, _pack_inputs(job), int(ex.cpus_per_job)): job
               for job in jobs}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        job = pending.pop(done[0])
        try:
            result, files = ray.get(done[0])
        except Exception as exc:  # the task raised, or its worker died
            yield job, _unwrap(exc)
            continue
        land_outputs(job, files)
        yield job, result


def _unwrap(exc: Exception) -> BaseException:
    """A task's own exception rather than Ray's wrapper, where Ray kept it."""
    cause = getattr(exc, "cause", None)
    return cause if isinstance(cause, BaseException) else exc
