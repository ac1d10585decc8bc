"""Every compared method's per-transition weights, from one pool of independent jobs.

Each method is a `WeightMethod` of ``WEIGHT_METHODS``: it refuses a pool it cannot weigh,
declares its jobs and assembles its weights from their results. The GAIL-per-cluster jobs
(ours, ours_no_cluster, kmeans), the f-MDP tracking policies (one per demonstrator group) and
ID-Random go into one process pool, so a 2-core machine stays busy throughout. ID-GAIL needs
the K = 1 GAIL policy, so its jobs are made once that job is done. Every method's weights come
out in the same schema, so `imitate` and `evaluate` treat them alike.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from oodil.adversarial.selection import KEEP_LAST, Selection
from oodil.clustering import ClusterModel, fit_clusters
from oodil.config.methods import METHODS
from oodil.config.settings import (
    BaselineConfig,
    ClusterConfig,
    Executor,
    GAILConfig,
)
from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights
from oodil.envs.target import TargetEnv
from oodil.runtime.job_cache import JobCache
from oodil.runtime.jobs import run_job
from oodil.runtime.parallel import run_jobs
from oodil.weighting.baselines.fmdp import FmdpResult, fmdp_jobs
from oodil.weighting.baselines.inverse_dynamics import IdJob, IdResult
from oodil.weighting.baselines.tracking import require_sim_state, state_scale
from oodil.weighting.scoring import CLUSTER_STAGE_MODEL, save_scorer_spec
from oodil.weighting.transfer import clustered_gail_weights, transfer_jobs


@dataclass(frozen=True)
class WeightSettings:
    gail: GAILConfig
    transfer_steps: int
    cluster: ClusterConfig
    baselines: BaselineConfig
    seed: int
    transfer_score: str = "transition"  # oodil.weighting.transferability's rules
    transfer_starts: str = "target"  # or own: each cluster's GAIL from its own start states
    transfer_scaling: str = "cluster"  # or pool: one input scaling for every D_k
    transfer_select: Selection = KEEP_LAST  # which checkpoint's D_k each cluster keeps


@dataclass
class WeightRun:
    """What every method's jobs and weights are made from, in one transfer stage."""

    demos: Demonstrations
    cluster_labels: np.ndarray  # the cluster stage's label per trajectory
    target: TargetEnv
    settings: WeightSettings
    models_dir: Path
    groups: dict[str, np.ndarray] = field(default_factory=dict)  # method -> label per traj


class WeightMethod(Protocol):
    """One compared method: what it needs of the pool, its jobs, and its weights."""

    name: str
    needs: tuple[str, ...]  # methods whose results its jobs are made from

    def check(self, demos: Demonstrations) -> None: ...

    def jobs(self, run: WeightRun, done: dict[str, list]) -> list: ...

    def assemble(self, run: WeightRun, results: list) -> Weights: ...


def _uniform_groups(demos: Demonstrations) -> np.ndarray:
    return np.zeros(demos.n_trajectories, dtype=np.int32)


@dataclass(frozen=True)
class ClusteredGail:
    """One GAIL per cluster, D_k read as the weight (ours, ours_no_cluster, kmeans)."""

    name: str
    clustering: str  # "stage": the cluster stage's clusters; else ClusterConfig.method
    needs: tuple[str, ...] = ()

    def check(self, demos: Demonstrations) -> None:
        pass

    def jobs(self, run: WeightRun, done: dict[str, list]) -> list:
        s = run.settings
        model: ClusterModel | None = None
        if self.clustering == "stage":
            labels = np.asarray(run.cluster_labels, dtype=np.int32)
        else:
            model, assignment = fit_clusters(run.demos, replace(s.cluster,
                                                                method=self.clustering), s.seed)
            labels = assignment.cluster.astype(np.int32)
        run.groups[self.name] = labels
        out = run.models_dir / self.name
        out.mkdir(parents=True, exist_ok=True)
        if model is not None:
            model.save(out / "clustering")
        save_scorer_spec(out, CLUSTER_STAGE_MODEL if model is None else "clustering",
                         s.transfer_score)
        return transfer_jobs(run.demos, self.name, labels, run.target, s.gail, s.transfer_steps,
                             s.seed, out, s.transfer_starts, s.transfer_scaling,
                             s.transfer_select)

    def assemble(self, run: WeightRun, results: list) -> Weights:
        return clustered_weights(run.demos, run.groups[self.name], results,
                                 run.settings.transfer_score)


def clustered_weights(demos: Demonstrations, traj_cluster: np.ndarray, results: list,
                      score: str = "transition") -> Weights:
    """A clustered GAIL's weights file from its per-cluster results."""
    return Weights.for_demos(demos, clustered_gail_weights(demos, traj_cluster, results, score),
                             np.asarray(traj_cluster, dtype=np.int32))


@dataclass(frozen=True)
class Fmdp:
    """A tracking policy per group, exp(-distance) as the weight (Cao et al. 2021)."""

    name: str
    by_source: bool  # group by the true `source` (fmdp_oracle), else by the cluster stage's
    needs: tuple[str, ...] = ()

    def check(self, demos: Demonstrations) -> None:
        require_sim_state(demos, self.name)

    def jobs(self, run: WeightRun, done: dict[str, list]) -> list:
        s = run.settings
        groups = (run.demos.source.astype(str) if self.by_source
                  else np.asarray(run.cluster_labels).astype(str))
        return fmdp_jobs(self.name, run.demos, groups, state_scale(run.demos), run.target,
                         s.gail, s.baselines, s.seed, run.models_dir / self.name)

    def assemble(self, run: WeightRun, results: list) -> Weights:
        demos = run.demos
        _, traj = demos.transition_index()
        per_traj = np.zeros(demos.n_trajectories, dtype=np.float32)
        groups = np.zeros(demos.n_trajectories, dtype=np.int32)
        # jobs finish in any order: number the groups by where they first appear
        results_by_start: list[FmdpResult] = sorted(results,
                                                    key=lambda r: int(r.trajectories[0]))
        for i, res in enumerate(results_by_start):
            per_traj[res.trajectories] = res.weights
            groups[res.trajectories] = i
        return Weights.for_demos(demos, per_traj[traj], groups)


@dataclass(frozen=True)
class InverseDynamics:
    """Closed-loop replay through inverse dynamics fitted on random actions (id_random) or on
    the K = 1 GAIL policy's rollouts (id_gail, whose steps it is charged)."""

    name: str
    needs: tuple[str, ...] = ()

    def check(self, demos: Demonstrations) -> None:
        require_sim_state(demos, self.name)

    def jobs(self, run: WeightRun, done: dict[str, list]) -> list:
        s = run.settings
        out = str(run.models_dir / self.name)
        if not self.needs:
            return [IdJob(self.name, run.demos, run.target, s.baselines, s.seed, out)]
        (gail_all,) = done[self.needs[0]]
        policy = run.models_dir / self.needs[0] / f"cluster_{gail_all.cluster}" / "policy.zip"
        return [IdJob(self.name, run.demos, run.target, s.baselines, s.seed, out, str(policy),
                      gail_all.env_steps)]

    def assemble(self, run: WeightRun, results: list) -> Weights:
        (res,) = results
        assert isinstance(res, IdResult)
        _, traj = run.demos.transition_index()
        return Weights.for_demos(run.demos, res.weights[traj], _uniform_groups(run.demos))


@dataclass(frozen=True)
class Fixed:
    """Weights without jobs: 1 everywhere (naive_gail) or the `transferable` label (oracle)."""

    name: str
    weight: Callable[[Demonstrations], np.ndarray]  # per trajectory
    groups: Callable[[Demonstrations], np.ndarray]
    needs: tuple[str, ...] = ()

    def check(self, demos: Demonstrations) -> None:
        self.weight(demos)

    def jobs(self, run: WeightRun, done: dict[str, list]) -> list:
        return []

    def assemble(self, run: WeightRun, results: list) -> Weights:
        _, traj = run.demos.transition_index()
        return Weights.for_demos(run.demos, self.weight(run.demos)[traj],
                                 self.groups(run.demos))


def require_labels(demos: Demonstrations) -> np.ndarray:
    if demos.transferable is None:
        raise ValueError("method 'oracle' needs the demonstrations' `transferable` labels, "
                         "and this pool has none")
    return demos.transferable


WEIGHT_METHODS: dict[str, WeightMethod] = {m.name: m for m in (
    ClusteredGail("ours", "stage"),
    ClusteredGail("ours_no_cluster", "none"),
    ClusteredGail("kmeans", "kmeans"),
    Fixed("naive_gail", lambda d: np.ones(d.n_trajectories, dtype=np.float32),
          _uniform_groups),
    InverseDynamics("id_random"),
    InverseDynamics("id_gail", needs=("ours_no_cluster",)),
    Fmdp("fmdp", by_source=False),
    Fmdp("fmdp_oracle", by_source=True),
    Fixed("oracle", lambda d: require_labels(d).astype(np.float32),
          lambda d: require_labels(d).astype(np.int32)),
)}
assert list(WEIGHT_METHODS) == list(METHODS), "every method of oodil.config.methods has its weights"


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
