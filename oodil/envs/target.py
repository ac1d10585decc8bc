"""The target environment as a picklable recipe: what a worker process needs to build its own
copy of the imitator's environment. Each scenario supplies one (``Scenario.target_env``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from gymnasium.vector import VectorEnv


class TargetEnv(Protocol):
    """``make(n)``: ``n`` copies of the target as one vector env; its time limit."""

    max_episode_steps: int

    def make(self, n: int) -> VectorEnv: ...
