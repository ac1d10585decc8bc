"""N MuJoCo envs of one dynamics stepped in a loop, with same-step autoreset: the imitator's env.

A step calls ``mujoco.mj_step`` on each env's compiled model and computes the v5 envs'
observation, reward and termination for all N envs at once (``LocomotionRule``), with the same
floating-point operations as the v5 envs, so every stream equals the gymnasium env's (tested).
Resets go through the gymnasium env, so its reset noise is the same too. ``reset_envs`` and
``advance`` step chosen envs with no time limit and no autoreset (the experts' rollouts, whose
episodes each start from their own seed). gymnasium's
``SyncVectorEnv`` would call each env's Python ``step`` and merge its info dict on every step;
that costs about as much as the physics (``benchmarks/mujoco_throughput.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from oodil.envs.mujoco_dynamics import MujocoDynamics, make_mujoco_env
from oodil.envs.seeding import per_env_seeds


@dataclass(frozen=True)
class LocomotionRule:
    """A v5 locomotion env's observation, reward and termination, over N envs at once.

    Hopper and Walker2d clip qvel to ±10 in obs and end an episode when unhealthy; HalfCheetah
    neither. Healthy: z and pitch (qpos[1], qpos[2]) inside their open ranges and, for Hopper,
    every value of (qpos ‖ qvel)[2:] inside its range. A robot with a ``max_pitch`` (its
    dynamics') also ends an episode once it tips past it.
    """

    forward_weight: float
    ctrl_weight: float
    healthy_reward: float = 0.0
    z_range: tuple[float, float] | None = None
    angle_range: tuple[float, float] | None = None
    state_range: tuple[float, float] | None = None
    terminate_when_unhealthy: bool = False
    clip_qvel: bool = False
    include_x: bool = False
    dynamics: MujocoDynamics | None = None  # where its max_pitch comes from

    @classmethod
    def of(cls, env: Any, include_x: bool, dynamics: MujocoDynamics | None = None
           ) -> LocomotionRule:
        """Read the rule's constants from an unwrapped v5 ``MujocoEnv``."""
        legged = hasattr(env, "_healthy_z_range")
        return cls(forward_weight=env._forward_reward_weight, ctrl_weight=env._ctrl_cost_weight,
                   healthy_reward=getattr(env, "_healthy_reward", 0.0),
                   z_range=getattr(env, "_healthy_z_range", None),
                   angle_range=getattr(env, "_healthy_angle_range", None),
                   state_range=getattr(env, "_healthy_state_range", None),
                   terminate_when_unhealthy=legged and env._terminate_when_unhealthy,
                   clip_qvel=legged, include_x=include_x, dynamics=dynamics)

    def obs(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        velocity = np.clip(qvel, -10, 10) if self.clip_qvel else qvel
        return np.concatenate([qpos if self.include_x else qpos[:, 1:], velocity], axis=1)

    def healthy(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        ok = np.ones(len(qpos), dtype=bool)
        if self.z_range is not None:
            ok &= (self.z_range[0] < qpos[:, 1]) & (qpos[:, 1] < self.z_range[1])
        if self.angle_range is not None:
            ok &= (self.angle_range[0] < qpos[:, 2]) & (qpos[:, 2] < self.angle_range[1])
        if self.state_range is not None:
            state = np.concatenate([qpos, qvel], axis=1)[:, 2:]
            ok &= ((self.state_range[0] < state) & (state < self.state_range[1])).all(axis=1)
        return ok

    def terminated(self, qpos: np.ndarray, healthy: np.ndarray) -> np.ndarray:
        ended = ~healthy & self.terminate_when_unhealthy
        return ended if self.dynamics is None else ended | self.dynamics.tipped(qpos[:, 2])

    def reward(self, x_velocity: np.ndarray, healthy: np.ndarray, actions: np.ndarray
               ) -> np.ndarray:
        rewards = self.forward_weight * x_velocity + healthy * self.healthy_reward
        return rewards - self.ctrl_weight * np.sum(np.square(actions), axis=1)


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
        first = self._envs[0]
        self._rule = LocomotionRule.of(first, include_x, self._wrapped[0].dynamics)
        self._frame_skip = first.frame_skip
        self._dt = first.dt
        self._nq, self._nv = first.model.nq, first.model.nv
        self._all = np.arange(self.num_envs)

    @property
    def time_limit(self) -> int | None:
        """The gymnasium env's own episode limit (its spec's ``max_episode_steps``)."""
        spec = self._wrapped[0].spec
        return None if spec is None else spec.max_episode_steps

    def sim_states(self, indices: np.ndarray | None = None) -> np.ndarray:
        """(envs, nq + nv) qpos ‖ qvel of envs ``indices`` (default: all): what ``reset_to``
        takes back."""
        envs = self._envs if indices is None else [self._envs[i] for i in indices]
        return np.stack([np.concatenate([e.data.qpos, e.data.qvel]) for e in envs])

    def reset_envs(self, indices: np.ndarray, seeds: np.ndarray) -> np.ndarray:
        """Reset envs ``indices`` with ``seeds`` through the gymnasium env (a new episode each);
        their float64 observations."""
        obs = np.stack([self._wrapped[i].reset(seed=int(s))[0]
                        for i, s in zip(indices, seeds, strict=True)])
        self._obs[indices] = obs
        self.steps[indices] = 0
        return obs

    def advance(self, indices: np.ndarray, actions: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """One step of envs ``indices`` with no time limit and no reset: their float64
        observations, rewards and terminations, as the gymnasium env's step gives them, and
        their sim_states after it."""
        actions = np.asarray(actions).reshape(len(indices), -1)
        qpos = np.empty((len(indices), self._nq))
        qvel = np.empty((len(indices), self._nv))
        x_before = np.empty(len(indices))
        for j, i in enumerate(indices):
            env = self._envs[i]
            data = env.data
            x_before[j] = data.qpos[0]
            data.ctrl[:] = actions[j]
            mujoco.mj_step(env.model, data, nstep=self._frame_skip)
            qpos[j] = data.qpos
            qvel[j] = data.qvel
        rule = self._rule
        x_velocity = (qpos[:, 0] - x_before) / self._dt
        healthy = rule.healthy(qpos, qvel)
        reward = rule.reward(x_velocity, healthy, actions)
        terminated = rule.terminated(qpos, healthy)
        obs = rule.obs(qpos, qvel)
        self._obs[indices] = obs
        return obs, reward, terminated, np.concatenate([qpos, qvel], axis=1)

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
        _, reward, terminated, _ = self.advance(self._all, actions)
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
