"""The target whose episodes begin at given simulator states (``transfer.starts: own``).

The authors' code resets each cluster's GAIL to start states of that cluster's own
demonstrations (``carlo/setup/main_gail_transfer2.py``, ``reset_with_obs(select_init_obs)``):
a cluster whose paths all begin in one region then spends its rollouts near them, instead of
a share of them. Any target env with ``reset_to(indices, states)`` (Driving, MuJoCo, Panda,
gym) can be wrapped; the states are the demonstrations' ``sim_state`` at t = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium.vector import VectorEnv

from oodil.envs.target import TargetEnv


@dataclass(frozen=True)
class StartingFrom:
    """A `TargetEnv` whose every episode begins at one of ``states``, drawn uniformly."""

    inner: TargetEnv
    states: np.ndarray  # (n, sim_state_dim)

    def __post_init__(self) -> None:
        if len(self.states) == 0:
            raise ValueError("StartingFrom needs at least one start state")

    @property
    def max_episode_steps(self) -> int:
        return self.inner.max_episode_steps

    def make(self, n: int) -> VectorEnv:
        return StartFromStates(self.inner.make(n), self.states)


class StartFromStates(VectorEnv):
    """Same-step autoreset like the env it wraps, but every new episode (after ``reset`` and
    after each end) is put at a start state drawn from ``states``; draws are seeded by the
    ``seed`` of ``reset``."""

    def __init__(self, env: VectorEnv, states: np.ndarray) -> None:
        if not hasattr(env, "reset_to"):
            raise ValueError(f"{type(env).__name__} cannot be reset to a stored state")
        self.env = env
        self.states = np.asarray(states, dtype=np.float64)
        self.num_envs = env.num_envs
        self.single_observation_space = env.single_observation_space
        self.single_action_space = env.single_action_space
        self.observation_space = env.observation_space
        self.action_space = env.action_space
        self.metadata = env.metadata
        self.rng = np.random.default_rng(0)

    def _restart(self, idx: np.ndarray) -> np.ndarray:
        picks = self.rng.integers(0, len(self.states), len(idx))
        return self.env.reset_to(idx, self.states[picks])

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            self.rng = np.random.default_rng(seed if isinstance(seed, int) else seed[0])
        obs, info = self.env.reset(seed=seed, options=options)
        obs = np.array(obs, copy=True)
        obs[:] = self._restart(np.arange(self.num_envs))
        return obs, info

    def step(self, actions: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(actions)
        done = np.asarray(terminated) | np.asarray(truncated)
        if done.any():
            obs = np.array(obs, copy=True)
            idx = np.flatnonzero(done)
            obs[idx] = self._restart(idx)
        return obs, reward, terminated, truncated, info

    def sim_states(self) -> np.ndarray:
        return self.env.sim_states()

    def close(self, **kwargs: Any) -> None:
        self.env.close()
