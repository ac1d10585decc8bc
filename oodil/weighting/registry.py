"""Every compared method's per-transition weights, from one pool of independent jobs.

The methods are found, not listed: every module of ``oodil.weighting.methods`` hands its
``METHODS`` (``oodil.weighting.method.WeightMethod``) to ``WEIGHT_METHODS``, in module order,
and `register` adds one from elsewhere (a test, a notebook). The GAIL-per-cluster jobs (ours,
ours_no_cluster, kmeans), the f-MDP tracking policies (one per demonstrator group) and
ID-Random go into one process pool, so a 2-core machine stays busy throughout. ID-GAIL needs
the K = 1 GAIL policy, so its jobs are made once that job is done. Every method's weights come
out in the same schema, so `imitate` and `evaluate` treat them alike.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from oodil.config.settings import Executor, Settings
from oodil.data.demos import Demonstrations
from oodil.data.names import check_path_name
from oodil.data.weights import Weights
from oodil.envs.target import TargetEnv
from oodil.runtime.job_cache import JobCache
from oodil.runtime.jobs import run_job
from oodil.runtime.parallel import run_jobs
from oodil.weighting.method import ROLES, WeightMethod, WeightRun, WeightSettings
from oodil.weighting.methods import FOUND

__all__ = ["WEIGHT_METHODS", "WeightMethod", "WeightSettings", "check_methods", "check_params",
           "comparison", "method_weights", "register", "with_needs"]

WEIGHT_METHODS: dict[str, WeightMethod] = {}


def register(method: WeightMethod) -> WeightMethod:
    """Add a method to ``WEIGHT_METHODS``; a name that is no safe path name (its weights and
    models are files named after it), a name taken, a need unknown or a role held by another
    method is refused."""
    check_path_name(method.name, "weighting method name")
    if method.name in WEIGHT_METHODS:
        raise ValueError(f"a weighting method named {method.name!r} is registered already")
    unknown = [n for n in method.needs if n not in WEIGHT_METHODS]
    if unknown:
        raise ValueError(f"method {method.name!r} needs {unknown}, which are not registered")
    if method.role:
        if method.role not in ROLES:
            raise ValueError(f"method {method.name!r} has role {method.role!r}; roles are "
                             f"{', '.join(ROLES)} or none")
        holder = [m.name for m in WEIGHT_METHODS.values() if m.role == method.role]
        if holder:
            raise ValueError(f"role {method.role!r} is {holder[0]}'s already")
    WEIGHT_METHODS[method.name] = method
    return method


def _register_found() -> None:
    """``oodil.weighting.methods``' methods in their order; one that needs another goes after
    every method that needs nothing."""
    for method in sorted(FOUND, key=lambda m: bool(m.needs)):
        register(method)


_register_found()


def check_methods(methods: list[str]) -> None:
    """Every name is a registered method, and there is at least one."""
    if not methods:
        raise ValueError("params 'methods' lists no method")
    unknown = [m for m in methods if m not in WEIGHT_METHODS]
    if unknown:
        raise ValueError(f"unknown methods {unknown}; known: {', '.join(WEIGHT_METHODS)}")


def check_params(params: dict) -> Settings:
    """Every setting of params.yaml checked: the typed settings, the scenario's block (its envs
    are made) and the method names."""
    from oodil.imitators import imitator_for
    from oodil.scenarios import build

    settings = Settings.from_params(params)
    check_methods(list(settings.methods))
    for stage in ("transfer", "imitate"):
        imitator_for(settings, stage)  # a name it knows, settings it can train with
    build(params)
    return settings


def comparison() -> dict[str, Any]:
    """What reports need of the methods: who holds each role (``proposed``, ``baseline``,
    ``upper_bound``) and the paper's column name of each method that has one."""
    roles = {role: next((m.name for m in WEIGHT_METHODS.values() if m.role == role), None)
             for role in ROLES}
    return {**roles, "paper_names": {m.name: m.paper_name for m in WEIGHT_METHODS.values()
                                     if m.paper_name}}


def with_needs(methods: list[str]) -> list[str]:
    """``methods`` and every method their jobs are made from, needed ones first."""
    out: list[str] = []
    for m in methods:
        for need in WEIGHT_METHODS[m].needs:
            if need not in out:
                out.append(need)
        if m not in out:
            out.append(m)
    return out


def method_weights(demos: Demonstrations, methods: list[str], cluster_labels: np.ndarray,
                   target: TargetEnv, s: WeightSettings, models_dir: Path,
                   executor: Executor | int,
                   on_done: Callable[[Any], None] | None = None,
                   cache: JobCache | None = None) -> tuple[dict[str, Weights], list]:
    """Weights for every method in ``methods`` and every job's result. Jobs run in rounds: a
    method's jobs go into the first round whose results it does not need; ``cache`` restores
    the jobs an interrupted run finished."""
    check_methods(methods)
    for m in methods:
        WEIGHT_METHODS[m].check(demos)
    run = WeightRun(demos, np.asarray(cluster_labels), target, s, models_dir)
    todo = with_needs(methods)
    done: dict[str, list] = {}
    results: list = []
    while todo:
        ready = [m for m in todo if all(n in done for n in WEIGHT_METHODS[m].needs)]
        jobs = [job for m in ready for job in WEIGHT_METHODS[m].jobs(run, done)]
        for m in ready:
            done[m] = []
            todo.remove(m)
        for res in run_jobs(run_job, jobs, executor, cache):
            done[res.method].append(res)
            results.append(res)
            if on_done is not None:
                on_done(res)
    weights = {m: WEIGHT_METHODS[m].assemble(run, done[m]) for m in methods}
    return weights, results
