"""Replaying demonstrations in the target environment from their own start states.

Both feasibility baselines (ID-Random / ID-GAIL and f-MDP, Cao et al. 2021) ask the same
question of a demonstration: started where the demonstration started, can the target follow
it? ``TrackingVectorEnv`` poses it: each slot resets the target env to a demonstration's first
``sim_state`` and asks, at every step, for the action that reaches the demonstration's next
state. The observation is (s, s*_{t+1} - s), the input of an inverse-dynamics model and of the
f-MDP policy alike. ``tracking_distances`` scores every demonstration by the discounted mean
distance between the states reached and the states shown (in units of the demonstrations' std),
charging ``fail_distance`` for every step the target could not take because its episode ended
early (a fall, a crash).
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import closing
from dataclasses import replace
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from oodil.data.demos import Demonstrations
from oodil.data.standardise import safe_std
from oodil.envs.target import TargetEnv

Act = Callable[[np.ndarray], np.ndarray]
NO_TIME_LIMIT = 10**9  # the inner env never truncates: a slot ends with its demonstration


def state_scale(demos: Demonstrations) -> np.ndarray:
    """Per-dimension std of the demonstrations' states (1 where constant): distance units."""
    return safe_std(demos.obs).astype(np.float64)


def tracking_input(s: np.ndarray, s_next: np.ndarray) -> np.ndarray:
    """(s, s' - s): what the inverse-dynamics model and the f-MDP policy both see."""
    return np.concatenate([s, s_next - s], axis=1)


def normalised_distance(reached: np.ndarray, target: np.ndarray, scale: np.ndarray
                        ) -> np.ndarray:
    """Root-mean-square difference per dimension, in std units: 0 = exactly on the path."""
    return np.sqrt((((reached - target) / scale) ** 2).mean(axis=-1))


def require_sim_state(demos: Demonstrations, method: str) -> None:
    if demos.sim_state is None:
        raise ValueError(f"method '{method}' resets the target env to each demonstration's "
                         "start and needs the 'sim_state' column, which these demonstrations "
                         "lack; drop it from 'methods' or add sim_state to the Parquet file")


class TrackingVectorEnv(VectorEnv):
    """N slots of the target env, each following one demonstration from its start state.

    ``sequential`` True hands out ``trajectories`` once each, in order (scoring); False draws
    them at random for ever (training the f-MDP policy). Same-step autoreset; ``final_obs`` at an
    episode end is (reached state, 0). Info per step: ``traj`` and ``t`` (the transition just
    taken) of every slot, ``distance`` to the demonstration's state, ``active`` (False for idle
    slots once a sequential queue is spent) and ``missed`` (transitions left undone when the
    target's episode ended before the demonstration's).
    """

    metadata: ClassVar[dict] = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, target: TargetEnv, num_envs: int, demos: Demonstrations,
                 trajectories: np.ndarray, scale: np.ndarray, seed: int,
                 sequential: bool = False) -> None:
        self.num_envs = int(num_envs)
        self.inner = replace(target, max_episode_steps=NO_TIME_LIMIT).make(self.num_envs)
        d = demos.obs_dim
        self.single_observation_space = gym.spaces.Box(-np.inf, np.inf, (2 * d,), np.float32)
        self.single_action_space = self.inner.single_action_space
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space,
                                                              self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self.demos, self.scale, self.sequential = demos, scale, sequential
        self.trajectories = np.asarray(trajectories, dtype=np.int64)
        self.starts = demos.sim_state[demos.offsets[:-1]]
        self.rng = np.random.default_rng(seed)
        self._queue = 0
        self.traj = np.full(self.num_envs, -1, dtype=np.int64)
        self.t = np.zeros(self.num_envs, dtype=np.int64)
        self.state = np.zeros((self.num_envs, d), dtype=np.float32)

    @property
    def any_active(self) -> bool:
        return bool((self.traj >= 0).any())

    def _next(self) -> int:
        if not self.sequential:
            return int(self.rng.choice(self.trajectories))
        if self._queue >= len(self.trajectories):
            return -1
        self._queue += 1
        return int(self.trajectories[self._queue - 1])

    def _start(self, slots: np.ndarray) -> None:
        trajs = np.array([self._next() for _ in slots], dtype=np.int64)
        self.traj[slots] = trajs
        self.t[slots] = 0
        live = slots[trajs >= 0]
        if len(live):
            self.state[live] = self.inner.reset_to(live, self.starts[self.traj[live]])

    def _target(self) -> np.ndarray:
        rows = self.demos.offsets[np.maximum(self.traj, 0)] + self.t + 1
        return self.demos.obs[np.minimum(rows, len(self.demos.obs) - 1)]

    def _obs(self) -> np.ndarray:
        return tracking_input(self.state, self._target())

    def reset(self, *, seed: int | None = None, options: dict | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            self.rng = np.random.default_rng(seed)
        self.inner.reset(seed=seed)
        self._queue = 0
        self._start(np.arange(self.num_envs))
        return self._obs(), {}

    def step(self, actions: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        target = self._target()
        obs, _true_reward, ended, cut, info = self.inner.step(actions)  # true reward unused
        reached = obs.copy()
        inner_done = ended | cut
        if inner_done.any():
            reached[inner_done] = info["final_obs"][inner_done]
        active = self.traj >= 0
        distance = normalised_distance(reached, target, self.scale)
        self.t += 1
        transitions = self.demos.lengths[np.maximum(self.traj, 0)] - 1
        finished = self.t >= transitions
        terminated = active & inner_done
        truncated = active & finished & ~terminated
        missed = np.where(terminated & ~finished, transitions - self.t, 0)
        step_info = {"traj": self.traj.copy(), "t": self.t - 1, "distance": distance,
                     "active": active, "missed": missed}
        self.state = obs.astype(np.float32)
        done = terminated | truncated | (~active & inner_done)
        reward = np.where(active, np.exp(-distance), 0.0).astype(np.float32)
        if done.any():
            step_info["final_obs"] = np.concatenate(
                [reached, np.zeros_like(reached)], axis=1).astype(np.float32)
            step_info["_final_obs"] = done.copy()
            self._start(np.flatnonzero(done & active))
        return self._obs(), reward, terminated, truncated, step_info

    def close(self, **kwargs: Any) -> None:
        self.inner.close()


def tracking_distances(target: TargetEnv, demos: Demonstrations, act: Act, scale: np.ndarray,
                       gamma: float, fail_distance: float, n_slots: int) -> np.ndarray:
    """Per trajectory: sum_t gamma^t d_t / sum_t gamma^t over its transitions, where d_t is the
    distance from the state the target reached (acting with ``act`` on (s, s*_{t+1} - s),
    closed loop) to the demonstration's, and ``fail_distance`` after an early end. At most
    ``n_slots`` copies of the target side by side: callers pass the count their own training
    held, so scoring needs no more memory than training did."""
    n = demos.n_trajectories
    env = TrackingVectorEnv(target, min(n_slots, n), demos, np.arange(n), scale, seed=0,
                            sequential=True)
    with closing(env):
        obs, _ = env.reset(seed=0)
        total = np.zeros(n)
        transitions = demos.lengths - 1
        while env.any_active:
            obs, _, _, _, info = env.step(act(obs))
            live = info["active"]
            traj, t = info["traj"][live], info["t"][live]
            total[traj] += gamma ** t * info["distance"][live]
            for j in np.flatnonzero(info["missed"][live] > 0):
                rest = np.arange(t[j] + 1, transitions[traj[j]])
                total[traj[j]] += fail_distance * (gamma ** rest).sum()
    norm = (1 - gamma ** transitions) / (1 - gamma) if gamma < 1 else transitions.astype(float)
    return total / norm
