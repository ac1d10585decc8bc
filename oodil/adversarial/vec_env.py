"""A gymnasium vector env seen by stable-baselines3, with the GAIL reward in place of the true one.

SB3 trains on ``VecEnv``; our environments are gymnasium ``VectorEnv``s with same-step autoreset
(numpy-vectorised, no per-env Python objects), so this adapter converts the API and, on every
step, records the transitions (s, s') (with the true last state at episode ends) and replaces the
environment's reward with the discriminator's, computed for all N envs in one batch. The true
reward is dropped here and never reaches the learner.

``bootstrap_terminal`` hides why an episode ended: every end is reported to SB3 as a time limit,
so PPO bootstraps from the last state's value. With GAIL's positive reward an episode that
*terminates* forfeits all later reward, so a policy learns to avoid ending it, including by
reaching the goal of a task that ends there (Panda stops its box just short of the goal). This
is the reward bias of Kostrikov et al. (ICLR 2019, "Discriminator-Actor-Critic", §4.2); treating
ends as time limits is the simplest cure that reads nothing but what the env already shows. Its
price: a failure end (the box knocked off) becomes as free as the goal.

``terminal_reward_fn`` is DAC's cure for both ends: a terminated episode is reported as
terminated, and its last reward gains the discounted return of the absorbing state that follows
it, gamma * (r(s_T, absorbing) + gamma / (1 - gamma) * r(absorbing, absorbing)), with both
rewards read from the discriminator, which learns them from the demonstrations' own ends (the
absorbing state remembers s_T: see ``oodil.adversarial.adversary.with_absorbing_ends``). The final
states of terminated episodes are kept for the discriminator (``pop_terminal_states``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from gymnasium.vector import VectorEnv
from stable_baselines3.common.vec_env import VecEnv

RewardFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
TerminalRewardFn = Callable[[np.ndarray], np.ndarray]


class ImitationVecEnv(VecEnv):
    def __init__(self, env: VectorEnv, reward_fn: RewardFn | None = None,
                 bootstrap_terminal: bool = False,
                 terminal_reward_fn: TerminalRewardFn | None = None,
                 record: bool = True) -> None:
        """``record`` False: no (s, s') kept for ``pop_transitions`` (an off-policy learner
        keeps its own)."""
        if bootstrap_terminal and terminal_reward_fn is not None:
            raise ValueError("bootstrap_terminal and terminal_reward_fn are two cures for the "
                             "same ends: choose one")
        self.env = env  # before VecEnv.__init__, which reads env attributes
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self.reward_fn = reward_fn
        self.bootstrap_terminal = bootstrap_terminal
        self.terminal_reward_fn = terminal_reward_fn
        self.record = record
        self._ends: list[np.ndarray] = []
        self._actions: np.ndarray | None = None
        self._last_obs: np.ndarray | None = None
        self._s: list[np.ndarray] = []
        self._s_next: list[np.ndarray] = []

    def reset(self) -> np.ndarray:
        seed = self._seeds[0]
        obs, _ = self.env.reset(seed=seed) if seed is not None else self.env.reset()
        self._reset_seeds()
        self._last_obs = obs
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        assert self._last_obs is not None, "reset() before step()"
        obs, _true_reward, terminated, truncated, info = self.env.step(self._actions)
        done = terminated | truncated
        s_next = obs.copy()
        if done.any():
            s_next[done] = info["final_obs"][done]
        if self.record:
            self._s.append(self._last_obs)
            self._s_next.append(s_next)
        reward = (np.zeros(self.num_envs, dtype=np.float32) if self.reward_fn is None
                  else self.reward_fn(self._last_obs, s_next).astype(np.float32))
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        timed_out = truncated & ~terminated
        ended = done & ~timed_out  # terminated, by the task's own rule
        if self.terminal_reward_fn is not None and ended.any():
            self._ends.append(s_next[ended])
            reward[ended] += self.terminal_reward_fn(s_next[ended]).astype(np.float32)
        for i in np.flatnonzero(done):
            infos[i] = {"terminal_observation": s_next[i],
                        "TimeLimit.truncated": bool(self.bootstrap_terminal or timed_out[i])}
        self._last_obs = obs
        return obs, reward, done, infos

    def pop_transitions(self) -> tuple[np.ndarray, np.ndarray]:
        """The (s, s') pairs visited since the last call, flattened over envs and steps."""
        if not self._s:
            d = self.observation_space.shape[0]
            return np.zeros((0, d), np.float32), np.zeros((0, d), np.float32)
        s, s_next = np.concatenate(self._s), np.concatenate(self._s_next)
        self._s, self._s_next = [], []
        return s, s_next

    def pop_terminal_states(self) -> np.ndarray:
        """The last states of the episodes that terminated since the last call (recorded only
        with ``terminal_reward_fn``): each is followed by the absorbing state."""
        d = self.observation_space.shape[0]
        ends = np.concatenate(self._ends) if self._ends else np.zeros((0, d), np.float32)
        self._ends = []
        return ends

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self.env, attr_name)] * self.num_envs

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None,
                   **kwargs: Any) -> list[Any]:
        return [getattr(self.env, method_name)(*args, **kwargs)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> Sequence[bool]:
        return [False] * self.num_envs
