"""What an imitator is: one algorithm that learns a policy in the target from demonstration
transitions drawn ∝ weight, and a discriminator whose D(s, s') the transfer stage reads.

The paper's weights "can be embedded into any imitation-learning-from-observations algorithm"
(§4.3); the final stage, the per-cluster transfer runs, fine-tuning and ``--adapt`` reach the
algorithm only through this shape. A module of ``oodil/imitators/`` defines its
``ALGORITHMS`` (``Algorithm`` entries); the registry (``oodil.imitators``) finds them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from oodil.adversarial.adversary import AdversarialResult, Evaluator, Progress
from oodil.adversarial.discriminator import TransitionDiscriminator
from oodil.adversarial.selection import Checkpoints

if TYPE_CHECKING:
    from gymnasium.vector import VectorEnv

    from oodil.config.settings import Settings

STAGES = ("transfer", "imitate")  # whose settings an imitator is built with


class Imitator(Protocol):
    """A configured imitation algorithm (picklable: jobs carry it to their workers)."""

    @property
    def name(self) -> str: ...  # the algorithm's registered name, recorded with its models

    @property
    def n_envs(self) -> int: ...  # copies of the target it steps together

    def train(self, make_env: Callable[[int], VectorEnv], demo_s: np.ndarray,
              demo_next: np.ndarray, weights: np.ndarray | None, total_steps: int, seed: int,
              *, evaluator: Evaluator | None = None, eval_every: int = 0,
              progress: Progress | None = None, init_policy: Any = None,
              init_discriminator: TransitionDiscriminator | None = None,
              demo_terminal: np.ndarray | None = None,
              checkpoints: Checkpoints | None = None,
              disc_scaling: tuple[np.ndarray, np.ndarray] | None = None
              ) -> AdversarialResult: ...


@dataclass(frozen=True)
class Algorithm:
    """A registered imitation algorithm: its name, how the settings configure it for a stage
    (``transfer`` or ``imitate``), and the SB3 class its saved policies load as (found by the
    policy class a zip names, so a policy file says which algorithm made it)."""

    name: str
    build: Callable[[Settings, str], Imitator]
    sb3_class: type
    description: str = ""
