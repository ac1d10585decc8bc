"""f-MDP (Cao et al., CoRL 2021): feasibility from a policy trained to track demonstrations.

Per demonstrator group, a policy pi(a | s, s*_{t+1} - s) is trained with PPO in the target env
to follow that group's demonstrations from their start states (reward exp(-d_t), d_t the
distance from the state reached to the demonstration's next state; an early end forfeits the
rest). The feasibility of a demonstration is exp(-D), D its discounted normalised tracking
distance under the trained policy (deterministic). Every demonstration is scored: the
authors' code scores only the first 4 trajectories of a group and copies the rest.

Written here because no library offers it; the policy optimiser is SB3 PPO with the gail
settings (the same ``make_ppo`` as GAIL).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback

from oodil.adversarial.gail import make_ppo, standardised_input
from oodil.adversarial.vec_env import ImitationVecEnv
from oodil.config.settings import BaselineConfig, GAILConfig
from oodil.data.demos import Demonstrations
from oodil.data.standardise import mean_and_std
from oodil.data.weights import Weights
from oodil.envs.target import TargetEnv
from oodil.runtime.job_cache import cached_result
from oodil.runtime.jobs import DeclaresFiles
from oodil.runtime.model_files import save_sb3
from oodil.runtime.progress import step_printer
from oodil.weighting.method import Role, WeightRun
from oodil.weighting.tracking import (
    TrackingVectorEnv,
    normalised_distance,
    require_sim_state,
    state_scale,
    tracking_distances,
    tracking_input,
)


@dataclass(frozen=True)
class FmdpJob(DeclaresFiles):
    OUTPUT = ("out_dir", "folder")
    method: str  # fmdp (groups = clusters) or fmdp_oracle (groups = sources)
    group: str
    trajectories: np.ndarray  # indices into demos of this group's demonstrations
    demos: Demonstrations
    scale: np.ndarray
    target: TargetEnv
    gail: GAILConfig
    cfg: BaselineConfig
    seed: int
    out_dir: str

    def run(self) -> FmdpResult:
        return run_fmdp_job(self)


@cached_result
@dataclass(frozen=True)
class FmdpResult:
    method: str
    group: str
    trajectories: np.ndarray
    weights: np.ndarray  # exp(-D) per trajectory of the group
    env_steps: int
    seconds: float

    @property
    def part(self) -> dict:
        return {"group": self.group}


class _Progress(BaseCallback):
    """A progress line after rollouts (the step printer decides which)."""

    def __init__(self, printer: Callable[[int, dict], None]) -> None:
        super().__init__()
        self.printer = printer

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        self.printer(int(self.num_timesteps), {})


def _input_statistics(demos: Demonstrations, trajectories: np.ndarray
                      ) -> tuple[list[float], list[float]]:
    """Mean and std of (s, s' - s) over the group's transitions: the policy's input layer."""
    part = demos.select(trajectories)
    x = tracking_input(*part.transitions())
    mean, std = mean_and_std(x)
    return mean.tolist(), std.tolist()


def run_fmdp_job(job: FmdpJob) -> FmdpResult:
    """Train the group's tracking policy, then score every demonstration of the group; the
    training copies of the target are closed before scoring builds its own, never both sets."""
    start = time.perf_counter()
    torch.manual_seed(job.seed)
    scale, d = job.scale, job.demos.obs_dim
    env = TrackingVectorEnv(job.target, job.gail.n_envs, job.demos, job.trajectories, scale,
                            job.seed)

    def tracking_reward(obs: np.ndarray, obs_next: np.ndarray) -> np.ndarray:
        goal = obs[:, :d] + obs[:, d:]
        return np.exp(-normalised_distance(obs_next[:, :d], goal, scale))

    venv = ImitationVecEnv(env, tracking_reward)
    venv.seed(job.seed)
    mean, std = _input_statistics(job.demos, job.trajectories)
    model = make_ppo(job.gail, venv, job.seed, standardised_input(mean, std))
    printer = step_printer(f"{job.method} group {job.group}", job.cfg.fmdp_steps, every=0.25)
    try:
        model.learn(total_timesteps=job.cfg.fmdp_steps, callback=_Progress(printer))
    finally:
        venv.close()
    distances = tracking_distances(
        job.target, job.demos.select(job.trajectories),
        lambda o: model.predict(o, deterministic=True)[0], scale, job.cfg.gamma,
        job.cfg.fail_distance, n_slots=job.gail.n_envs)
    weights = np.exp(-distances)
    out = Path(job.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    save_sb3(model, out / "policy.zip")
    seconds = time.perf_counter() - start
    (out / "job.json").write_text(json.dumps({
        "method": job.method, "group": job.group, "trajectories": len(job.trajectories),
        "env_steps": int(model.num_timesteps),
        "seed": job.seed, "mean_distance": float(distances.mean()),
        "mean_weight": float(weights.mean())}, indent=2) + "\n")
    return FmdpResult(job.method, job.group, job.trajectories, weights,
                      int(model.num_timesteps), seconds)


def fmdp_jobs(method: str, demos: Demonstrations, groups: np.ndarray, scale: np.ndarray,
              target: TargetEnv, gail: GAILConfig, cfg: BaselineConfig, seed: int,
              out_dir: Path) -> list[FmdpJob]:
    """One job per demonstrator group (``groups``: one label per trajectory), its folder
    numbered in order of first appearance (a label read from data never becomes a path;
    ``job.json`` records it)."""
    jobs = []
    for i, g in enumerate(dict.fromkeys(groups.tolist())):
        jobs.append(FmdpJob(method, str(g), np.flatnonzero(groups == g), demos, scale, target,
                            gail, cfg, seed * 1000 + 500 + i, str(out_dir / f"group_{i}")))
    return jobs


@dataclass(frozen=True)
class Fmdp:
    """A tracking policy per group, exp(-distance) as the weight."""

    name: str
    description: str
    by_source: bool  # group by the true `source` (fmdp_oracle), else by the cluster stage's
    role: Role = ""
    paper_name: str = ""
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


METHODS = (
    Fmdp("fmdp", "a tracking policy per group of the cluster stage's clusters (f-MDP), "
                 "exp(-distance)", by_source=False),
    # the paper's f-MDP grouped demonstrations by their demonstrator: its f-MDP column
    Fmdp("fmdp_oracle", "f-MDP with the true demonstrator groups (`source`): information no "
                        "user has", by_source=True, paper_name="f-MDP"),
)
