"""ID-Random and ID-GAIL (Cao et al., RA-L 2021; the paper's stronger variant).

An inverse-dynamics model g(s, s' - s) -> a is fitted on the imitator's own transitions in the
target env: random actions (ID-Random) or the rollouts of a GAIL policy trained on all the
demonstrations (ID-GAIL). Each demonstration is then replayed closed loop from its start state
with a = g(s, s*_{t+1} - s) and scored by its tracking distance. A distance means little on its
own (some states are simply harder to hit), so it is calibrated against the imitator's own
trajectories, which are feasible by construction: a demonstration's weight is the conformal
p-value (1 + #{calibration distances >= its distance}) / (1 + #calibration). A demonstration
the target tracks as well as its own trajectories gets a weight near the top; one it cannot
follow at all gets 1 / (1 + #calibration), never exactly 0, so sampling stays defined.

Written here because neither SB3 nor the `imitation` library has this baseline.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from oodil.config.settings import BaselineConfig
from oodil.data.demos import Demonstrations
from oodil.data.standardise import mean_and_std
from oodil.data.weights import Weights
from oodil.envs.target import TargetEnv
from oodil.imitators import load_policy
from oodil.runtime.job_cache import cached_result
from oodil.runtime.jobs import DeclaresFiles
from oodil.weighting.method import Role, WeightRun, uniform_groups
from oodil.weighting.tracking import (
    require_sim_state,
    state_scale,
    tracking_distances,
    tracking_input,
)

Policy = Callable[[np.ndarray], np.ndarray]  # obs batch -> action batch


class InverseDynamics(nn.Module):
    """MLP g(s, s' - s) -> a on standardised inputs, output clipped to the action bounds."""

    def __init__(self, x_mean: np.ndarray, x_std: np.ndarray, low: np.ndarray,
                 high: np.ndarray, hidden: tuple[int, ...]) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        width = len(x_mean)
        for h in hidden:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        layers.append(nn.Linear(width, len(low)))
        self.net = nn.Sequential(*layers)
        for name, v in (("x_mean", x_mean), ("x_std", x_std), ("low", low), ("high", high)):
            self.register_buffer(name, torch.as_tensor(v, dtype=torch.float32))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net((x - self.x_mean) / self.x_std)

    @torch.no_grad()
    def act(self, x: np.ndarray) -> np.ndarray:
        """Actions for inputs (s, s' - s), within the action space."""
        a = self(torch.as_tensor(x, dtype=torch.float32))
        return torch.maximum(torch.minimum(a, self.high), self.low).numpy()


def fit_inverse_dynamics(s: np.ndarray, a: np.ndarray, s_next: np.ndarray, low: np.ndarray,
                         high: np.ndarray, cfg: BaselineConfig, seed: int) -> InverseDynamics:
    """Least squares on (s, s' - s) -> a with Adam, a fixed number of epochs."""
    torch.manual_seed(seed)
    x = tracking_input(s, s_next).astype(np.float32)
    model = InverseDynamics(*mean_and_std(x), np.asarray(low), np.asarray(high),
                            tuple(cfg.id_hidden))
    xt = torch.as_tensor(x)
    at = torch.as_tensor(np.asarray(a, dtype=np.float32).reshape(len(x), -1))
    opt = torch.optim.Adam(model.parameters(), lr=cfg.id_learning_rate)
    gen = torch.Generator().manual_seed(seed)
    for _ in range(cfg.id_epochs):
        for idx in torch.randperm(len(x), generator=gen).split(cfg.id_batch_size):
            loss = ((model(xt[idx]) - at[idx]) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    model.eval()
    return model


@dataclass
class Rollouts:
    """The imitator's own experience: flat transitions, and its complete episodes as
    demonstrations (with sim_state) for calibration."""

    s: np.ndarray
    a: np.ndarray
    s_next: np.ndarray
    episodes: Demonstrations
    low: np.ndarray  # the action space's bounds
    high: np.ndarray


def collect_rollouts(target: TargetEnv, policy: Policy | None, steps: int, n_envs: int,
                     seed: int) -> Rollouts:
    """``steps`` transitions of ``policy`` (None: uniform random actions) in the target env."""
    env = target.make(n_envs)
    with closing(env):
        rng = np.random.default_rng(seed)
        obs, _ = env.reset(seed=seed)
        states = env.sim_states()
        low, high = env.single_action_space.low, env.single_action_space.high
        open_obs = [[o] for o in obs]
        open_sim = [[x] for x in states]
        s_l, a_l, n_l, finished = [], [], [], []
        for _ in range(max(1, steps // n_envs)):
            act = (rng.uniform(low, high, (n_envs, len(low))) if policy is None
                   else policy(obs)).astype(np.float32)
            nxt, _true_reward, ended, cut, info = env.step(act)  # true reward unused
            reached = nxt.copy()
            done = ended | cut
            if done.any():
                reached[done] = info["final_obs"][done]
            s_l.append(obs)
            a_l.append(act)
            n_l.append(reached)
            new_states = env.sim_states()
            for i in range(n_envs):
                open_obs[i].append(reached[i])
                if done[i]:
                    finished.append((np.array(open_obs[i]),
                                     np.array(open_sim[i] + [open_sim[i][-1]])))
                    open_obs[i], open_sim[i] = [nxt[i]], [new_states[i]]
                else:
                    open_sim[i].append(new_states[i])
            obs = nxt
    finished = [f for f in finished if len(f[0]) >= 2]
    if not finished:
        raise ValueError("the imitator's rollouts completed no episode; raise "
                         "baselines.id_rollout_steps")
    lengths = np.array([len(o) for o, _ in finished])
    episodes = Demonstrations(
        traj_id=np.arange(len(finished), dtype=np.int64),
        offsets=np.concatenate([[0], np.cumsum(lengths)]),
        obs=np.concatenate([o for o, _ in finished]).astype(np.float32),
        source=np.full(len(finished), "imitator"),
        sim_state=np.concatenate([x for _, x in finished]).astype(np.float64))
    return Rollouts(np.concatenate(s_l), np.concatenate(a_l), np.concatenate(n_l), episodes,
                    low, high)


def calibrated_weights(distances: np.ndarray, calibration: np.ndarray) -> np.ndarray:
    """Conformal p-value of each distance among the calibration distances (higher = feasible)."""
    cal = np.sort(np.asarray(calibration, dtype=np.float64))
    at_least = len(cal) - np.searchsorted(cal, distances, side="left")
    return (1.0 + at_least) / (1.0 + len(cal))


def inverse_dynamics_weights(demos: Demonstrations, target: TargetEnv, cfg: BaselineConfig,
                             policy: Policy | None, seed: int) -> tuple[np.ndarray, dict]:
    """Per-trajectory feasibility weights of ID-Random (``policy`` None) or ID-GAIL."""
    rollouts = collect_rollouts(target, policy, cfg.id_rollout_steps, cfg.id_n_envs, seed)
    g = fit_inverse_dynamics(rollouts.s, rollouts.a, rollouts.s_next, rollouts.low,
                             rollouts.high, cfg, seed)
    scale = state_scale(demos)
    # calibration episodes come from a separate rollout: g never trained on them
    held_out = collect_rollouts(target, policy, cfg.id_calibration_steps, cfg.id_n_envs,
                                seed + 1)
    episodes = held_out.episodes
    n_cal = min(cfg.id_calibration_episodes, episodes.n_trajectories)
    cal_set = episodes.select(np.arange(n_cal))
    calibration = tracking_distances(target, cal_set, g.act, scale, cfg.gamma,
                                     cfg.fail_distance, n_slots=cfg.id_n_envs)
    distances = tracking_distances(target, demos, g.act, scale, cfg.gamma, cfg.fail_distance,
                                   n_slots=cfg.id_n_envs)
    info = {"rollout_transitions": len(rollouts.s),
            "calibration_transitions": len(held_out.s), "calibration_episodes": n_cal,
            "calibration_distance_median": float(np.median(calibration)),
            "demo_distance_median": float(np.median(distances))}
    return calibrated_weights(distances, calibration), info


@dataclass(frozen=True)
class IdJob(DeclaresFiles):
    INPUTS = ("policy_path",)
    OUTPUT = ("out_dir", "folder")
    method: str  # id_random | id_gail
    demos: Demonstrations
    target: TargetEnv
    cfg: BaselineConfig
    seed: int
    out_dir: str
    policy_path: str | None = None  # the SB3 zip whose rollouts train g (None: random actions)
    policy_steps: int = 0  # env steps spent training that policy (charged to this method)

    def run(self) -> IdResult:
        return run_id_job(self)


@cached_result
@dataclass(frozen=True)
class IdResult:
    method: str
    weights: np.ndarray  # per trajectory
    env_steps: int
    seconds: float

    @property
    def part(self) -> dict:
        return {}


def run_id_job(job: IdJob) -> IdResult:
    """Fit g on the imitator's rollouts, then weight every demonstration."""
    start = time.perf_counter()
    policy = None
    if job.policy_path is not None:
        model = load_policy(job.policy_path)
        model.set_random_seed(job.seed)
        policy = lambda obs: model.predict(obs, deterministic=False)[0]  # noqa: E731
    weights, info = inverse_dynamics_weights(job.demos, job.target, job.cfg, policy, job.seed)
    env_steps = (job.policy_steps + info["rollout_transitions"]
                 + info["calibration_transitions"])
    seconds = time.perf_counter() - start
    out = Path(job.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "job.json").write_text(json.dumps({
        "method": job.method, "seed": job.seed, "policy": job.policy_path, **info,
        "env_steps": env_steps,
        "mean_weight": float(weights.mean())}, indent=2) + "\n")
    return IdResult(job.method, weights.astype(np.float32), env_steps, seconds)


@dataclass(frozen=True)
class IdReplay:
    """Closed-loop replay through inverse dynamics fitted on random actions (id_random) or on
    the rollouts of the policy of the method it ``needs`` (id_gail, charged that policy's
    steps)."""

    name: str
    description: str
    role: Role = ""
    paper_name: str = ""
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
        return Weights.for_demos(run.demos, res.weights[traj], uniform_groups(run.demos))


METHODS = (
    IdReplay("id_random", "inverse dynamics fitted on random actions, closed-loop replay",
             paper_name="ID-Random"),
    IdReplay("id_gail", "inverse dynamics fitted on a GAIL policy's rollouts, closed-loop "
                        "replay", paper_name="ID-GAIL", needs=("ours_no_cluster",)),
)
