"""Evaluation on the target environment: deterministic policy, fixed seeds, true reward.

This is the only place where the environment's reward is read.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from gymnasium.vector import VectorEnv

Act = Callable[[np.ndarray], np.ndarray]
REPLICATE_STRIDE = 10_000  # evaluation seeds between replicates


def evaluation_seed(*, replicate: int, evaluate_seed: int) -> int:
    """The first evaluation episode's seed: ``evaluate.seed`` plus 10,000 per replicate
    ``seed``, so every replicate is evaluated on episodes of its own."""
    return int(evaluate_seed) + REPLICATE_STRIDE * int(replicate)


@dataclass(frozen=True)
class EvalResult:
    returns: np.ndarray  # (episodes,)
    success: np.ndarray | None  # (episodes,) bool; None where the env has no success flag
    lengths: np.ndarray  # (episodes,)

    def summary(self) -> dict:
        return {"return_mean": float(self.returns.mean()), "return_std": float(self.returns.std()),
                "success_rate": None if self.success is None else float(self.success.mean()),
                "episode_length_mean": float(self.lengths.mean()), "episodes": len(self.returns)}


def evaluate(act: Act, make_env: Callable[[int], VectorEnv], episodes: int, seed: int
             ) -> EvalResult:
    """One episode per car of an ``episodes``-car vector env seeded with ``seed``, every car
    driven by ``act`` (deterministic), each episode counted once from its start to its end."""
    env = make_env(episodes)
    with closing(env):
        obs, _ = env.reset(seed=seed)
        returns = np.zeros(episodes)
        lengths = np.zeros(episodes, dtype=np.int64)
        success = np.zeros(episodes, dtype=bool)
        running = np.ones(episodes, dtype=bool)
        has_success = False  # MuJoCo tasks have none: their success_rate is None
        while running.any():
            obs, reward, terminated, truncated, info = env.step(act(obs))
            returns[running] += reward[running]
            lengths[running] += 1
            done = (terminated | truncated) & running
            if done.any() and "success" in info:
                has_success = True
                success[done] = info["success"][done]
            running &= ~done
    return EvalResult(returns=returns, success=success if has_success else None,
                      lengths=lengths)


def evaluate_policy(path: str | Path, make_env: Callable[[int], VectorEnv], episodes: int,
                    seed: int) -> EvalResult:
    """A saved policy (SB3 zip of any registered imitator), deterministic, on the fixed seeds
    ``seed``, ``seed + 1``, …"""
    from oodil.imitators import load_policy

    model = load_policy(path)
    return evaluate(lambda o: model.predict(o, deterministic=True)[0], make_env, episodes, seed)
