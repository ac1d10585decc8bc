"""The demonstrators of each source: TRPO experts (MuJoCo) or the handmade rules (Driving).

A MuJoCo expert is trained with sb3-contrib's TRPO, as the paper's were, on the true reward of
*that source's* dynamics (nothing of the target's reward is used), with the rl-zoo settings for
Hopper (which reach about 3,700 on stock Hopper in 1M steps; PPO at rl-zoo-like settings gave
our gravity-9.8 expert only 1,533 in 1M steps), and saved with its observation normaliser (SB3
``VecNormalize``). Experts always act on the standard v5 observation (no
x-position); whether demonstrations store x is the scenario's choice, made at rollout time.
Every demonstrator is evaluated on its own dynamics, so the pool's quality is on record.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
from sb3_contrib import TRPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

from oodil.config.settings import ExpertConfig
from oodil.data.demos import Demonstrations
from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.runtime.model_files import load_sb3, load_vecnormalize, save_sb3
from oodil.runtime.progress import silence_sb3


class _Progress(BaseCallback):
    def __init__(self, report: Callable[[int], None]) -> None:
        super().__init__()
        self.report = report

    def _on_rollout_end(self) -> None:
        self.report(int(self.num_timesteps))

    def _on_step(self) -> bool:
        return True


def train_expert(scenario: str, dynamics: dict, cfg: ExpertConfig, seed: int,
                 progress: Callable[[int], None] | None = None) -> tuple[TRPO, VecNormalize]:
    venv = make_vec_env(lambda: make_mujoco_env(scenario, dynamics), n_envs=cfg.n_envs,
                        seed=seed)
    venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=cfg.gamma)
    model = TRPO("MlpPolicy", venv, n_steps=cfg.n_steps, batch_size=cfg.batch_size,
                 learning_rate=cfg.learning_rate, gamma=cfg.gamma, gae_lambda=cfg.gae_lambda,
                 cg_max_steps=cfg.cg_max_steps, cg_damping=cfg.cg_damping,
                 n_critic_updates=cfg.n_critic_updates, target_kl=cfg.target_kl, seed=seed,
                 device="cpu", verbose=0, policy_kwargs={"net_arch": list(cfg.policy_hidden)})
    silence_sb3(model)
    model.learn(total_timesteps=cfg.steps,
                callback=_Progress(progress) if progress is not None else None)
    return model, venv


def save_expert(path: str | os.PathLike, model: TRPO, norm: VecNormalize) -> None:
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    save_sb3(model, path / "policy.zip")
    norm.save(str(path / "vecnormalize.pkl"))


class Expert:
    """A saved expert: deterministic actions from raw (x-free) observations."""

    def __init__(self, path: str | os.PathLike) -> None:
        path = Path(path)
        if not (path / "policy.zip").exists():
            raise FileNotFoundError(f"no expert in {path}: run `dvc repro` (its experts stage)")
        self.model = load_sb3(TRPO, path / "policy.zip")
        norm: VecNormalize = load_vecnormalize(path / "vecnormalize.pkl")
        self.obs_rms, self.clip, self.eps = norm.obs_rms, norm.clip_obs, norm.epsilon

    def act(self, obs: np.ndarray) -> np.ndarray:
        x = np.clip((obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.eps),
                    -self.clip, self.clip)
        return self.model.predict(x, deterministic=True)[0]


def rollout_demos(expert: Expert, scenario: str, dynamics: dict, n: int, seed: int,
                  source: str, steps: int = 1000, include_x: bool = False,
                  first_traj_id: int = 0,
                  on_steps: Callable[[int], None] | None = None
                  ) -> tuple[Demonstrations, np.ndarray]:
    """``n`` demonstrations of up to ``steps`` interaction steps (episode ``i`` reset with seed
    ``seed + i``); returns them and the true return of each on the source's own dynamics.

    The simulator always reports x (it is qpos[0], the first entry of the observation); the
    expert acts on the observation without it, and ``include_x`` decides what is stored.
    """
    env = make_mujoco_env(scenario, dynamics, include_x=True)
    first = 0 if include_x else 1
    obs_l, state_l, act_l, rew_l, lengths, returns = [], [], [], [], [], []
    for i in range(n):
        obs, info = env.reset(seed=seed + i)
        o, s, a, r = [obs[first:]], [info["sim_state"]], [], []
        for _ in range(steps):
            action = expert.act(obs[None, 1:])[0]
            obs, reward, terminated, truncated, info = env.step(action)
            o.append(obs[first:])
            s.append(info["sim_state"])
            a.append(action)
            r.append(reward)
            if terminated or truncated:
                break
        a.append(np.full_like(a[0], np.nan))
        r.append(np.nan)
        obs_l += o
        state_l += s
        act_l += a
        rew_l += r
        lengths.append(len(o))
        returns.append(float(np.nansum(r)))
        if on_steps is not None:
            on_steps(len(o) - 1)
    env.close()
    demos = Demonstrations(
        traj_id=np.arange(first_traj_id, first_traj_id + n, dtype=np.int64),
        offsets=np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
        obs=np.asarray(obs_l, dtype=np.float32), source=np.full(n, source, dtype=object),
        sim_state=np.asarray(state_l), action=np.asarray(act_l, dtype=np.float32),
        reward=np.asarray(rew_l, dtype=np.float32))
    return demos, np.asarray(returns)


def return_summary(returns: np.ndarray, lengths: np.ndarray) -> dict:
    """What experts.json says of a demonstrator's episodes on its own dynamics."""
    return {"return_mean": round(float(np.mean(returns)), 2),
            "return_std": round(float(np.std(returns)), 2),
            "episode_length_mean": round(float(np.mean(lengths)), 1),
            "episodes": len(returns)}
