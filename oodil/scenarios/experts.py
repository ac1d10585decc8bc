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
import random
import shutil
from collections.abc import Callable
from contextlib import closing
from functools import partial
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from sb3_contrib import TRPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.policies import BaseModel
from stable_baselines3.common.vec_env import VecNormalize

from oodil.config.settings import ExpertConfig
from oodil.data.demos import Demonstrations
from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.envs.mujoco_vector import MujocoVectorEnv
from oodil.runtime.model_files import load_sb3, load_vecnormalize, save_sb3
from oodil.runtime.progress import silence_sb3
from oodil.runtime.threads import one_torch_thread
from oodil.scenarios.base import Rollouts, falls_too_often


class _Progress(BaseCallback):
    def __init__(self, report: Callable[[int], None]) -> None:
        super().__init__()
        self.report = report

    def _on_rollout_end(self) -> None:
        self.report(int(self.num_timesteps))

    def _on_step(self) -> bool:
        return True


def train_expert(scenario: str, dynamics: dict, cfg: ExpertConfig, seed: int,
                 progress: Callable[[int], None] | None = None,
                 callback: BaseCallback | None = None) -> tuple[TRPO, VecNormalize]:
    """TRPO on the source's true reward, in one torch thread: the same seed gives the same
    expert whatever the machine's core count (two threads train another one). ``callback``
    (an SB3 callback) sees the training as it goes."""
    with one_torch_thread():
        venv = make_vec_env(partial(make_mujoco_env, scenario, dynamics), n_envs=cfg.n_envs,
                            seed=seed)
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=cfg.gamma)
        model = TRPO("MlpPolicy", venv, n_steps=cfg.n_steps, batch_size=cfg.batch_size,
                     learning_rate=cfg.learning_rate, gamma=cfg.gamma,
                     gae_lambda=cfg.gae_lambda, cg_max_steps=cfg.cg_max_steps,
                     cg_damping=cfg.cg_damping, n_critic_updates=cfg.n_critic_updates,
                     target_kl=cfg.target_kl, seed=seed, device="cpu", verbose=0,
                     policy_kwargs={"net_arch": list(cfg.policy_hidden)})
        silence_sb3(model)
        callbacks = [c for c in (_Progress(progress) if progress is not None else None,
                                 callback) if c is not None]
        model.learn(total_timesteps=cfg.steps, callback=CallbackList(callbacks))
    return model, venv


SELECT_SEED = 20_000  # the checkpoints' episodes: other seeds than the final evaluation's


class KeepBest(BaseCallback):
    """Every ``every`` env steps (at the end of the rollout that crosses it), the policy and
    its normaliser are saved under ``folder`` and judged by ``judge(folder) -> (share of
    episodes that ran to the time limit, mean return)`` on the source's own dynamics; the
    best is kept in ``folder / "best"`` (ties: the later one). The training is untouched: the
    random states the judging draws from are put back."""

    def __init__(self, every: int, folder: Path, judge: Callable[[Path], tuple[float, float]]
                 ) -> None:
        super().__init__()
        self.every, self.folder, self.judge = every, folder, judge
        self.kept_step = 0
        self.best: tuple[float, float] | None = None
        self.table: list[dict] = []

    def consider(self, step: int) -> None:
        candidate = self.folder / "candidate"
        save_expert(candidate, self.model, self.model.get_vec_normalize_env())
        state = random.getstate(), np.random.get_state()
        with torch.random.fork_rng(devices=[]):  # loading a policy draws its initial weights
            full, ret = self.judge(candidate)
        random.setstate(state[0])
        np.random.set_state(state[1])
        self.table.append({"step": step, "full_length_share": round(full, 3),
                           "return_mean": round(ret, 2)})
        if self.best is None or (full, ret) >= self.best:
            self.best = (full, ret)
            self.kept_step = step
            shutil.rmtree(self.folder / "best", ignore_errors=True)
            candidate.rename(self.folder / "best")

    def _on_rollout_end(self) -> None:
        step = int(self.num_timesteps)
        if step // self.every > (step - self.model.n_steps * self.model.n_envs) // self.every:
            self.consider(step)

    def _on_step(self) -> bool:
        return True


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
        policy = self.model.policy
        self._actor = [partial(F.linear, weight=m.weight, bias=m.bias)
                       if isinstance(m, torch.nn.Linear) else m.forward
                       for m in (*policy.mlp_extractor.policy_net, policy.action_net)]

    def act(self, obs: np.ndarray) -> np.ndarray:
        """One action per row of ``obs`` (n, d), each row run through the policy as a batch of
        its own: the bits of SB3's ``predict`` on that row alone, whatever the other rows
        (torch's one-row and many-row matrix products round differently)."""
        x = np.clip((obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.eps),
                    -self.clip, self.clip)
        policy = self.model.policy
        with torch.no_grad():
            rows = BaseModel.extract_features(policy, torch.as_tensor(x),
                                              policy.pi_features_extractor)
            out = []
            for row in rows.split(1):
                for layer in self._actor:
                    row = layer(row)
                out.append(row)
            actions = torch.cat(out).numpy()
        space = policy.action_space
        return np.clip(actions.reshape(-1, *space.shape), space.low, space.high)


ROLLOUT_ENVS = 32  # episodes stepped side by side; the demonstrations do not depend on it


def rollout_demos(expert: Expert, scenario: str, dynamics: dict, n: int, seed: int,
                  source: str, steps: int = 1000, include_x: bool = False,
                  first_traj_id: int = 0,
                  on_steps: Callable[[int], None] | None = None,
                  n_envs: int = ROLLOUT_ENVS, min_length: int = 1) -> Rollouts:
    """``n`` demonstrations of up to ``steps`` interaction steps, with the true return of each
    on the source's own dynamics: the first ``n`` episodes (episode ``i`` reset with seed
    ``seed + i``) of at least ``min_length`` states. An episode that ends sooner (a fall) is
    not kept and the next seed is rolled in its place; ``Rollouts.rolled_again`` counts them.

    The simulator always reports x (it is qpos[0], the first entry of the observation); the
    expert acts on the observation without it, and ``include_x`` decides what is stored.
    Up to ``n_envs`` episodes run side by side (``MujocoVectorEnv``: the gymnasium env's
    physics bit for bit) and ``Expert.act`` gives each row its own action, so the result is
    that of the episodes rolled out one after another with the gymnasium env.
    """
    if n < 1 or n_envs < 1:
        raise ValueError(f"rollout_demos needs n >= 1 and n_envs >= 1, got {n} and {n_envs}")
    envs = MujocoVectorEnv(min(n_envs, n), scenario, dynamics, include_x=True)
    with closing(envs):
        limit = steps if envs.time_limit is None else min(steps, envs.time_limit)
        if not 1 <= min_length <= limit + 1:
            raise ValueError(f"rollout_demos needs 1 <= min_length <= {limit + 1} states (episodes "
                             f"of up to {limit} steps), got {min_length}")
        first = 0 if include_x else 1
        lanes = np.arange(envs.num_envs)
        obs_dim = envs.single_observation_space.shape[0]
        act_dim = envs.single_action_space.shape[0]
        obs = np.empty((len(lanes), limit + 1, obs_dim))
        states = np.empty((len(lanes), limit + 1, envs.sim_states(lanes[:1]).shape[1]))
        actions = np.empty((len(lanes), limit + 1, act_dim), dtype=np.float32)
        rewards = np.empty((len(lanes), limit + 1))
        t = np.zeros(len(lanes), dtype=np.int64)
        episode = lanes.copy()
        obs[lanes, 0] = envs.reset_envs(lanes, seed + episode)
        states[lanes, 0] = envs.sim_states(lanes)
        parts: dict[int, tuple] = {}  # kept episodes by their number
        rolled_again = 0
        next_episode = len(lanes)
        active = lanes
        while active.size:
            step = t[active]
            act = expert.act(obs[active, step, 1:])
            actions[active, step] = act
            obs_next, reward, terminated, state = envs.advance(active, act)
            rewards[active, step] = reward
            t[active] = step = step + 1
            obs[active, step] = obs_next
            states[active, step] = state
            ended = active[terminated | (step >= limit)]
            for lane in ended:
                length = t[lane]
                if length + 1 < min_length:
                    rolled_again += 1
                    if rolled_again > n:
                        raise falls_too_often(source, rolled_again, len(parts), n, min_length)
                    continue
                parts[int(episode[lane])] = (obs[lane, :length + 1, first:].astype(np.float32),
                                             states[lane, :length + 1].copy(),
                                             np.concatenate([actions[lane, :length],
                                                             np.full((1, act_dim), np.nan,
                                                                     np.float32)]),
                                             np.append(rewards[lane, :length], np.nan))
                if on_steps is not None:
                    on_steps(int(length))
            running = active.size - ended.size
            restart = ended[:max(0, n - len(parts) - running)]
            if restart.size:
                episode[restart] = next_episode + np.arange(restart.size)
                next_episode += restart.size
                t[restart] = 0
                obs[restart, 0] = envs.reset_envs(restart, seed + episode[restart])
                states[restart, 0] = envs.sim_states(restart)
            active = np.setdiff1d(active, ended[restart.size:])
    o, s, a, r = (list(x) for x in zip(*(parts[k] for k in sorted(parts)), strict=True))
    demos = Demonstrations(
        traj_id=np.arange(first_traj_id, first_traj_id + n, dtype=np.int64),
        offsets=np.concatenate([[0], np.cumsum([len(x) for x in o])]).astype(np.int64),
        obs=np.concatenate(o), source=np.full(n, source, dtype=object),
        sim_state=np.concatenate(s), action=np.concatenate(a),
        reward=np.concatenate(r).astype(np.float32))
    return Rollouts(demos, np.asarray([float(np.nansum(x)) for x in r]), rolled_again)


def return_summary(returns: np.ndarray, lengths: np.ndarray) -> dict:
    """What experts.json says of a demonstrator's episodes on its own dynamics."""
    return {"return_mean": round(float(np.mean(returns)), 2),
            "return_std": round(float(np.std(returns)), 2),
            "episode_length_mean": round(float(np.mean(lengths)), 1),
            "episodes": len(returns)}
