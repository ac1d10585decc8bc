"""Running independent training jobs (per-cluster GAILs, seeds) on the local cores.

One process per job slot, one torch thread per process: on a 2-core laptop two jobs run at
full speed side by side instead of fighting over threads. ``n_workers`` 1 runs the jobs in this
process, in order (what the tests use).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, TypeVar

import torch

T = TypeVar("T")
R = TypeVar("R")


def _init_worker() -> None:
    torch.set_num_threads(1)


def default_workers() -> int:
    import os

    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def run_jobs(fn: Callable[[T], R], jobs: Iterable[T], n_workers: int) -> Iterator[R]:
    """Yield ``fn(job)`` for every job, as each finishes (order not kept when parallel)."""
    jobs = list(jobs)
    if n_workers <= 1 or len(jobs) <= 1:
        previous = torch.get_num_threads()
        torch.set_num_threads(1)
        try:
            for job in jobs:
                yield fn(job)
        finally:
            torch.set_num_threads(previous)
        return
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=min(n_workers, len(jobs)), mp_context=ctx,
                             initializer=_init_worker) as pool:
        futures = [pool.submit(fn, job) for job in jobs]
        for future in as_completed(futures):
            yield future.result()


def resolve_workers(value: Any) -> int:
    """``n_workers`` from params: an int, or "auto" for every core this process may use."""
    if value in (None, "auto"):
        return default_workers()
    n = int(value)
    if n < 1:
        raise ValueError(f"n_workers must be >= 1 or 'auto', got {value}")
    return n
