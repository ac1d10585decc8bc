"""Transferability (paper §4.2, Eqs. 5-6): one state-only GAIL per cluster in the target env.

The discriminator D_k of cluster k, trained against the imitator's own policy, scores every
transition of that cluster: w(s, s') = D_k(s, s'), the probability that the imitator produced it.
Clusters are independent jobs (``oodil.weighting`` runs them side by side with the baselines').

``score: trajectory`` (``oodil.transferability``) is our stated alternative to Eq. 6 for pools
dominated by one kind of demonstration.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from oodil.adversarial.gail import save_gail, train_gail
from oodil.data.demos import Demonstrations
from oodil.envs.target import TargetEnv
from oodil.jobs import DeclaresFiles
from oodil.progress import step_printer
from oodil.settings import GAILConfig
from oodil.transferability import trajectory_score


@dataclass(frozen=True)
class TransferJob(DeclaresFiles):
    OUTPUT = ("out_dir", "folder")
    method: str
    cluster: int
    s: np.ndarray  # (n, obs_dim) demonstration states of this cluster's transitions
    s_next: np.ndarray  # (n, obs_dim) the states that follow them
    env: TargetEnv
    gail: GAILConfig
    steps: int
    seed: int
    out_dir: str  # where this job saves its policy and discriminator
    terminal: np.ndarray | None = None  # per transition: s' ended its trajectory by termination

    def run(self) -> TransferResult:
        return run_transfer_job(self)


@dataclass(frozen=True)
class TransferResult:
    method: str
    cluster: int
    weights: np.ndarray  # D_k(s, s') for the job's transitions, in order
    env_steps: int
    seconds: float

    @property
    def part(self) -> dict:
        return {"cluster": self.cluster}


def run_transfer_job(job: TransferJob) -> TransferResult:
    """GAIL on one cluster; returns D_k on that cluster's transitions and saves both models."""
    result = train_gail(job.env.make, job.s, job.s_next, None, job.gail, job.steps, job.seed,
                        demo_terminal=job.terminal,
                        progress=step_printer(f"transfer {job.method} cluster {job.cluster}",
                                              job.steps, every=0.25))
    weights = result.discriminator.probability_policy(job.s, job.s_next)
    out = Path(job.out_dir)
    save_gail(result, out / "policy.zip", out / "discriminator.pt", out / "job.json",
              {"method": job.method, "cluster": job.cluster, "transitions": len(job.s),
               "seed": job.seed, "mean_weight": float(weights.mean())})
    return TransferResult(job.method, job.cluster, weights.astype(np.float32),
                          result.env_steps, result.seconds)


def transfer_jobs(demos: Demonstrations, method: str, traj_cluster: np.ndarray, env: TargetEnv,
                  gail: GAILConfig, steps: int, seed: int, out_dir: Path) -> list[TransferJob]:
    """One job per non-empty cluster; seeds differ per cluster but are fixed by ``seed``."""
    rows, traj = demos.transition_index()
    trans_cluster = np.asarray(traj_cluster)[traj]
    terminal = demos.terminal_transitions(env.max_episode_steps)
    jobs = []
    for k in np.unique(trans_cluster):
        s, s_next = demos.transitions(rows[trans_cluster == k])
        jobs.append(TransferJob(method, int(k), s, s_next, env, gail,
                                steps, seed * 1000 + int(k), str(out_dir / f"cluster_{k}"),
                                terminal[trans_cluster == k]))
    return jobs


def clustered_gail_weights(demos: Demonstrations, traj_cluster: np.ndarray,
                           results: list[TransferResult], score: str = "transition"
                           ) -> np.ndarray:
    """Per transition: D_k of its cluster k (``results``: one per cluster); with ``score``
    trajectory, the geometric mean over each trajectory instead."""
    rows, traj = demos.transition_index()
    w = np.zeros(len(rows), dtype=np.float32)
    trans_cluster = np.asarray(traj_cluster)[traj]
    for res in results:
        w[trans_cluster == res.cluster] = res.weights
    return trajectory_score(w, traj) if score == "trajectory" else w
