"""Transferability (paper §4.2, Eqs. 5-6): one state-only adversarial imitator per cluster
in the target env (``transfer.algorithm``; the paper: GAIL).

The discriminator D_k of cluster k, trained against the imitator's own policy, scores every
transition of that cluster: D_k(s, s'), the probability that the imitator produced it, kept as its
logit; ``transfer.score`` (``oodil.weighting.transferability``) turns the logits into weights.
Clusters are independent jobs (``oodil.weighting.registry`` runs them side by side with the
baselines'). With ``transfer.starts: own`` a cluster's episodes begin at its own demonstrations'
start states (``oodil.envs.starts``); with ``transfer.scaling: pool`` every D_k standardises its
input by the whole pool's statistics.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from oodil.adversarial.adversary import save_adversarial
from oodil.adversarial.selection import KEEP_LAST, LeastDistinguishable, Selection
from oodil.data.demos import Demonstrations
from oodil.data.standardise import mean_and_std
from oodil.envs.starts import StartingFrom
from oodil.envs.target import TargetEnv
from oodil.imitators import Imitator
from oodil.runtime.job_cache import cached_result
from oodil.runtime.jobs import DeclaresFiles
from oodil.runtime.progress import step_printer
from oodil.weighting.method import WeightSettings
from oodil.weighting.transferability import sigmoid, transferability


@dataclass(frozen=True)
class TransferJob(DeclaresFiles):
    OUTPUT = ("out_dir", "folder")
    method: str
    cluster: int
    s: np.ndarray  # (n, obs_dim) demonstration states of this cluster's transitions
    s_next: np.ndarray  # (n, obs_dim) the states that follow them
    env: TargetEnv
    imitator: Imitator
    steps: int
    seed: int
    out_dir: str  # where this job saves its policy and discriminator
    terminal: np.ndarray | None = None  # per transition: s' ended its trajectory by termination
    starts: np.ndarray | None = None  # sim_states its episodes begin at; None: the target's own
    disc_scaling: tuple[np.ndarray, np.ndarray] | None = None  # D_k's input mean, std
    holdout: np.ndarray | None = None  # per transition: held out to choose the D_k kept
    selection: Selection = KEEP_LAST  # which checkpoint's D_k is kept (with holdout)
    traj: np.ndarray | None = None  # per transition: its trajectory (closest_length's reference)

    def run(self) -> TransferResult:
        return run_transfer_job(self)


@cached_result
@dataclass(frozen=True)
class TransferResult:
    method: str
    cluster: int
    logits: np.ndarray  # logit D_k(s, s') for the job's transitions, in order
    env_steps: int
    seconds: float

    @property
    def weights(self) -> np.ndarray:
        """D_k(s, s') itself."""
        return sigmoid(self.logits).astype(np.float32)

    @property
    def part(self) -> dict:
        return {"cluster": self.cluster}


def run_transfer_job(job: TransferJob) -> TransferResult:
    """GAIL on one cluster; returns D_k's logits on that cluster's transitions and saves both
    models."""
    env = job.env if job.starts is None else StartingFrom(job.env, job.starts)
    weights, checkpoints = job.selection.checkpoints(job.s, job.s_next, None, job.holdout,
                                                     job.steps, job.seed,
                                                     keep_discriminator=True, traj=job.traj,
                                                     make_env=env.make)
    result = job.imitator.train(
        env.make, job.s, job.s_next, weights, job.steps, job.seed, demo_terminal=job.terminal,
        disc_scaling=job.disc_scaling, checkpoints=checkpoints,
        progress=step_printer(f"transfer {job.method} cluster {job.cluster}", job.steps,
                              every=0.25))
    logits = result.discriminator.logit_policy(job.s, job.s_next)
    out = Path(job.out_dir)
    save_adversarial(result, out / "policy.zip", out / "discriminator.pt", out / "job.json",
                     {"method": job.method, "cluster": job.cluster, "transitions": len(job.s),
                      "seed": job.seed, "mean_weight": float(sigmoid(logits).mean()),
                      "starts": "target" if job.starts is None else f"{len(job.starts)} own",
                      "algorithm": job.imitator.name})
    return TransferResult(job.method, job.cluster, logits.astype(np.float32),
                          result.env_steps, result.seconds)


def transfer_jobs(demos: Demonstrations, method: str, traj_cluster: np.ndarray, env: TargetEnv,
                  imitator: Imitator, steps: int, seed: int, out_dir: Path,
                  starts: str = "target", scaling: str = "cluster",
                  select: Selection = KEEP_LAST,
                  pool_scaling: tuple[np.ndarray, np.ndarray] | None = None
                  ) -> list[TransferJob]:
    """One job per non-empty cluster; seeds differ per cluster but are fixed by ``seed``.
    ``starts`` own: each job's episodes begin at its own trajectories' first ``sim_state``
    (the target's starts where the pool has none); ``scaling`` pool: one input scaling,
    the whole pool's (``demos``', or ``pool_scaling``: the mean and std of the pool the
    other discriminators were trained on), for every discriminator; ``select``
    (``selection_rule``): with
    least_distinguishable, a cluster of 2 or more trajectories holds a share out and keeps the
    D_k of its least distinguishable checkpoint (a cluster of one keeps its last); with
    closest_length (closest_states, closest_ends), every cluster keeps the D_k of its
    checkpoint whose episodes last as long as (visit states closest to, end closest to) its
    demonstrations'."""
    traj_cluster = np.asarray(traj_cluster)
    rows, traj = demos.transition_index()
    trans_cluster = traj_cluster[traj]
    terminal = demos.terminal_transitions(env.max_episode_steps)
    first_states = (demos.sim_state[demos.offsets[:-1]]
                    if starts == "own" and demos.sim_state is not None else None)
    disc_scaling = None
    if scaling == "pool":
        disc_scaling = (pool_scaling if pool_scaling is not None
                        else mean_and_std(np.concatenate(demos.transitions(rows))))
    jobs = []
    for k in np.unique(trans_cluster):
        s, s_next = demos.transitions(rows[trans_cluster == k])
        own = None if first_states is None else first_states[traj_cluster == k]
        job_seed = seed * 1000 + int(k)
        member = traj[trans_cluster == k]
        held = select.held_out(member, job_seed) if len(np.unique(member)) > 1 else None
        rule = (KEEP_LAST if held is None and isinstance(select, LeastDistinguishable)
                else select)
        jobs.append(TransferJob(method, int(k), s, s_next, env, imitator,
                                steps, job_seed, str(out_dir / f"cluster_{k}"),
                                terminal[trans_cluster == k], own, disc_scaling, held,
                                rule, member))
    return jobs


def jobs_under(settings: WeightSettings, demos: Demonstrations, method: str,
               traj_cluster: np.ndarray, env: TargetEnv, out_dir: Path,
               pool_scaling: tuple[np.ndarray, np.ndarray] | None = None) -> list[TransferJob]:
    """``transfer_jobs`` under the ``transfer`` settings every per-cluster GAIL reads (the
    transfer stage's methods and ``--adapt``'s new clusters alike)."""
    return transfer_jobs(demos, method, traj_cluster, env, settings.imitator,
                         settings.transfer_steps, settings.seed, out_dir,
                         settings.transfer_starts, settings.transfer_scaling,
                         settings.transfer_select, pool_scaling)


def clustered_logits(demos: Demonstrations, traj_cluster: np.ndarray,
                     results: list[TransferResult]) -> np.ndarray:
    """Per transition: the logit of its cluster's D_k (``results``: one per cluster)."""
    rows, traj = demos.transition_index()
    logits = np.zeros(len(rows), dtype=np.float32)
    trans_cluster = np.asarray(traj_cluster)[traj]
    for res in results:
        logits[trans_cluster == res.cluster] = res.logits
    return logits


def clustered_gail_weights(demos: Demonstrations, traj_cluster: np.ndarray,
                           results: list[TransferResult], score: str = "transition"
                           ) -> np.ndarray:
    """Per transition: its cluster's D_k turned into a weight by rule ``score``."""
    _, traj = demos.transition_index()
    return transferability(clustered_logits(demos, traj_cluster, results), traj, score)
