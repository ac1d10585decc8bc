"""N MuJoCo envs of one dynamics stepped in a loop, with same-step autoreset: the imitator's env.

gymnasium's ``SyncVectorEnv`` would do, but it merges every sub-env's info dict (x-position,
reward terms, ``sim_state``) on every step; GAIL needs none of that, so this loop calls the raw
``MujocoEnv`` (no wrappers), applies the time limit itself and reports only ``final_obs`` (and
``sim_state`` on request), which keeps the learner close to the simulator's own speed
(``benchmarks/mujoco_throughput.py``).
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.envs.seeding import per_env_seeds


class MujocoVectorEnv(VectorEnv):
    """Env i reset with ``seed + i`` behaves as ``make_mujoco_env(...)`` reset with that seed."""

    metadata: ClassVar[dict] = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, num_envs: int, scenario: str, dynamics: dict, include_x: bool = False,
                 max_episode_steps: int = 1000, with_sim_state: bool = False) -> None:
        self.num_envs = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.with_sim_state = with_sim_state
        self._wrapped = [make_mujoco_env(scenario, dynamics, include_x)
                         for _ in range(self.num_envs)]
        self._envs = [e.unwrapped for e in self._wrapped]
        self.single_observation_space = self._wrapped[0].observation_space
        self.single_action_space = self._wrapped[0].action_space
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space,
                                                              self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self._obs = np.zeros((self.num_envs, *self.single_observation_space.shape), np.float64)
        self.steps = np.zeros(self.num_envs, dtype=np.int64)

    def sim_states(self) -> np.ndarray:
        """(num_envs, nq + nv) qpos ‖ qvel of every env: what ``reset_to`` takes back."""
        return np.stack([np.concatenate([e.data.qpos, e.data.qvel]) for e in self._envs])

    def reset_to(self, indices: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Put envs ``indices`` at stored sim_states (a new episode each); their observations."""
        idx = np.asarray(indices, dtype=np.int64)
        states = np.asarray(states, dtype=np.float64).reshape(len(idx), -1)
        obs = np.zeros((len(idx), *self.single_observation_space.shape), np.float32)
        for j, i in enumerate(idx):
            env = self._envs[i]
            nq = env.model.nq
            if states.shape[1] != nq + env.model.nv:
                raise ValueError(f"sim_state must have {nq + env.model.nv} values "
                                 f"(qpos ‖ qvel), got {states.shape[1]}")
            env.set_state(states[j, :nq], states[j, nq:])
            self._obs[i] = env._get_obs()
            obs[j] = self._obs[i]
            self.steps[i] = 0
        return obs

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        seeds = per_env_seeds(seed, self.num_envs)
        for i, (env, s) in enumerate(zip(self._wrapped, seeds, strict=True)):
            self._obs[i] = env.reset(seed=s)[0]
        self.steps[:] = 0
        info = {"sim_state": self.sim_states()} if self.with_sim_state else {}
        return self._obs.astype(np.float32), info

    def step(self, actions: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        actions = np.asarray(actions).reshape(self.num_envs, -1)
        reward = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        for i, env in enumerate(self._envs):
            self._obs[i], reward[i], terminated[i], _, _ = env.step(actions[i])
        self.steps += 1
        truncated = (self.steps >= self.max_episode_steps) & ~terminated
        done = terminated | truncated
        infos: dict[str, Any] = {}
        if self.with_sim_state:
            infos["sim_state"] = self.sim_states()
        if done.any():
            infos["final_obs"] = self._obs.astype(np.float32)
            infos["_final_obs"] = done.copy()
            for i in np.flatnonzero(done):
                self._obs[i] = self._envs[i].reset()[0]
                self.steps[i] = 0
        return self._obs.astype(np.float32), reward, terminated, truncated, infos

    def close(self, **kwargs: Any) -> None:
        for env in self._wrapped:
            env.close()
