"""Every compared method's per-transition weights, from one pool of independent jobs.

The GAIL-per-cluster jobs (ours, ours_no_cluster, kmeans), the f-MDP tracking policies (one
per demonstrator group) and ID-Random go into one process pool, so a 2-core machine stays busy
throughout. ID-GAIL needs the K = 1 GAIL policy, so it runs once that job is done. Every
method's weights come out in the same schema, so `imitate` and `evaluate` treat them alike.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from oodil.baselines.fmdp import FmdpJob, FmdpResult, fmdp_jobs, run_fmdp_job
from oodil.baselines.inverse_dynamics import IdJob, IdResult, run_id_job
from oodil.baselines.tracking import require_sim_state, state_scale
from oodil.clustering import ClusterModel, fit_clusters
from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights
from oodil.methods import CLUSTERED_GAIL, FEASIBILITY, FMDP, NEEDS_ALL_DEMO_GAIL
from oodil.parallel import run_jobs
from oodil.scenarios import TargetEnv
from oodil.scoring import CLUSTER_STAGE_MODEL, save_scorer_spec
from oodil.settings import BaselineConfig, ClusterConfig, Executor, GAILConfig
from oodil.transfer import (
    TransferJob,
    TransferResult,
    check_score,
    run_transfer_job,
    trajectory_score,
    transfer_jobs,
)


@dataclass(frozen=True)
class WeightSettings:
    gail: GAILConfig
    transfer_steps: int
    cluster: ClusterConfig
    baselines: BaselineConfig
    seed: int
    transfer_score: str = "transition"  # Eq. 6 per transition, or per trajectory (transfer.py)


def _run(job: Any) -> Any:
    """One job of any kind (the pool takes a single function)."""
    if isinstance(job, TransferJob):
        return run_transfer_job(job)
    if isinstance(job, FmdpJob):
        return run_fmdp_job(job)
    return run_id_job(job)


def cost_entry(res: TransferResult | FmdpResult | IdResult) -> dict:
    """One row of the stage's cost.json: which method, which part, steps and seconds."""
    if isinstance(res, TransferResult):
        method, part = res.method, {"cluster": res.cluster}
    elif isinstance(res, FmdpResult):
        method, part = res.method, {"group": res.group}
    else:
        method, part = res.method, {}
    return {"method": method, **part, "env_steps": res.env_steps,
            "seconds": round(res.seconds, 2)}


def require_labels(demos: Demonstrations) -> None:
    if demos.transferable is None:
        raise ValueError("method 'oracle' needs the demonstrations' `transferable` labels, "
                         "and this pool has none")


def method_weights(demos: Demonstrations, methods: list[str], cluster_labels: np.ndarray,
                   target: TargetEnv, s: WeightSettings, models_dir: Path,
                   executor: Executor | int,
                   on_done=None) -> tuple[dict[str, Weights], list]:
    """Weights for every method in ``methods`` (naive_gail: uniform) and every job's result."""
    check_score(s.transfer_score)
    for m in FEASIBILITY:
        if m in methods:
            require_sim_state(demos, m)
    if "oracle" in methods:
        require_labels(demos)
    clusterings = {}
    for method, (labels, model) in clusterings_for(methods, cluster_labels, demos, s.cluster,
                                                   s.seed).items():
        clusterings[method] = labels
        (models_dir / method).mkdir(parents=True, exist_ok=True)
        if model is not None:
            model.save(models_dir / method / "clustering")
        save_scorer_spec(models_dir / method,
                         CLUSTER_STAGE_MODEL if model is None else "clustering",
                         s.transfer_score)
    jobs: list = [job for method, labels in clusterings.items()
                  for job in transfer_jobs(demos, method, labels, target, s.gail,
                                           s.transfer_steps, s.seed, models_dir / method)]
    scale = state_scale(demos) if demos.sim_state is not None else None
    for method in FMDP:
        if method in methods:
            groups = (demos.source.astype(str) if method == "fmdp_oracle"
                      else np.asarray(cluster_labels).astype(str))
            jobs += fmdp_jobs(method, demos, groups, scale, target, s.gail, s.baselines,
                              s.seed, models_dir / method)
    if "id_random" in methods:
        jobs.append(IdJob("id_random", demos, target, s.baselines, s.seed,
                          str(models_dir / "id_random")))
    results = []

    def collect(res: Any) -> None:
        results.append(res)
        if on_done is not None:
            on_done(res)

    for res in run_jobs(_run, jobs, executor):
        collect(res)
    if "id_gail" in methods:
        gail_all = next(r for r in results
                        if isinstance(r, TransferResult) and r.method == "ours_no_cluster")
        for res in run_jobs(_run, [IdJob(
                "id_gail", demos, target, s.baselines, s.seed, str(models_dir / "id_gail"),
                str(models_dir / "ours_no_cluster" / "cluster_0" / "policy.zip"),
                gail_all.env_steps)], executor):
            collect(res)
    return assemble_weights(demos, methods, clusterings, results, s.transfer_score), results


def assemble_weights(demos: Demonstrations, methods: list[str],
                     clusterings: dict[str, np.ndarray], results: list,
                     score: str = "transition") -> dict[str, Weights]:
    """Every method's weights from its jobs' results (a clustered GAIL: each cluster's D_k on
    that cluster's transitions; naive_gail: 1)."""
    rows, traj = demos.transition_index()
    one_cluster = np.zeros(demos.n_trajectories, dtype=np.int32)
    out = {}
    for method in methods:
        if method in CLUSTERED_GAIL:
            w = np.zeros(len(rows), dtype=np.float32)
            trans_cluster = clusterings[method][traj]
            for res in results:
                if isinstance(res, TransferResult) and res.method == method:
                    w[trans_cluster == res.cluster] = res.weights
            if score == "trajectory":
                w = trajectory_score(w, traj)
            out[method] = Weights.for_demos(demos, w, clusterings[method])
        elif method in FMDP:
            per_traj = np.zeros(demos.n_trajectories, dtype=np.float32)
            groups = np.zeros(demos.n_trajectories, dtype=np.int32)
            # jobs finish in any order: number the groups by where they first appear
            fmdp = sorted((r for r in results
                           if isinstance(r, FmdpResult) and r.method == method),
                          key=lambda r: int(r.trajectories[0]))
            for i, res in enumerate(fmdp):
                per_traj[res.trajectories] = res.weights
                groups[res.trajectories] = i
            out[method] = Weights.for_demos(demos, per_traj[traj], groups)
        elif method in ("id_random", "id_gail"):
            res = next(r for r in results if isinstance(r, IdResult) and r.method == method)
            out[method] = Weights.for_demos(demos, res.weights[traj], one_cluster)
        elif method == "oracle":
            require_labels(demos)
            out[method] = Weights.for_demos(
                demos, demos.transferable[traj].astype(np.float32),
                demos.transferable.astype(np.int32))
        else:  # naive_gail
            out[method] = Weights.for_demos(demos, np.ones(len(rows), dtype=np.float32),
                                            one_cluster)
    return out


def clusterings_for(methods: list[str], cluster_labels: np.ndarray, demos: Demonstrations,
                    cluster_cfg: ClusterConfig, seed: int
                    ) -> dict[str, tuple[np.ndarray, ClusterModel | None]]:
    """For every method that measures transferability by GAIL: its cluster label per
    trajectory and the clustering model that assigns new trajectories the same way (None for
    ``ours``: the cluster stage's model)."""
    out: dict[str, tuple[np.ndarray, ClusterModel | None]] = {}
    for m in methods:
        if m == "ours":
            out[m] = (np.asarray(cluster_labels, dtype=np.int32), None)
        elif m == "kmeans":
            model, assignment = fit_clusters(demos, replace(cluster_cfg, method="kmeans"), seed)
            out[m] = (assignment.cluster.astype(np.int32), model)
    if "ours_no_cluster" in methods or NEEDS_ALL_DEMO_GAIL & set(methods):
        model, assignment = fit_clusters(demos, replace(cluster_cfg, method="none"), seed)
        out["ours_no_cluster"] = (assignment.cluster.astype(np.int32), model)
    return out
