"""What a weighting method is: a name, what it needs of the pool, its jobs and its weights.

A method module (``oodil/weighting/methods/<module>.py``) defines its ``METHODS``, a tuple of
objects with this shape; the registry finds them there. ``role`` says where the comparison puts
a method (``proposed``: the paper's method; ``baseline``: plain GAIL, what ``proposed`` must beat;
``upper_bound``: the labels' weights; empty for the rest) and ``paper_name`` the column of the
paper's tables its figures sit in, if any. Reports learn both from the registry.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Protocol

import numpy as np

from oodil.adversarial.selection import KEEP_LAST, Selection, selection_rule
from oodil.config.settings import BaselineConfig, ClusterConfig, GAILConfig, Settings
from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights
from oodil.envs.target import TargetEnv
from oodil.imitators import Imitator, imitator_for

Role = Literal["proposed", "baseline", "upper_bound", ""]
ROLES: tuple[Role, ...] = ("proposed", "baseline", "upper_bound")


@dataclass(frozen=True)
class WeightSettings:
    gail: GAILConfig  # f-MDP's PPO settings (``gail`` with ``transfer.gail`` on top)
    imitator: Imitator  # the per-cluster runs' (``transfer.algorithm``)
    transfer_steps: int
    cluster: ClusterConfig
    baselines: BaselineConfig
    seed: int
    transfer_score: str = "transition"  # oodil.weighting.transferability's rules
    transfer_starts: str = "target"  # or own: each cluster's GAIL from its own start states
    transfer_scaling: str = "cluster"  # or pool: one input scaling for every D_k
    transfer_select: Selection = KEEP_LAST  # which checkpoint's D_k each cluster keeps

    @classmethod
    def from_settings(cls, settings: Settings) -> WeightSettings:
        """The ``transfer`` settings as every per-cluster GAIL reads them: the transfer
        stage's and ``--adapt``'s new clusters' alike."""
        t = settings.transfer
        return cls(gail=settings.transfer_gail, imitator=imitator_for(settings, "transfer"),
                   transfer_steps=t.steps, cluster=settings.cluster,
                   baselines=settings.baselines, seed=settings.seed, transfer_score=t.score,
                   transfer_starts=t.starts, transfer_scaling=t.scaling,
                   transfer_select=selection_rule(t.select, t.checkpoint_every, t.holdout))


@dataclass
class WeightRun:
    """What every method's jobs and weights are made from, in one transfer stage."""

    demos: Demonstrations
    cluster_labels: np.ndarray  # the cluster stage's label per trajectory
    target: TargetEnv
    settings: WeightSettings
    models_dir: Path
    groups: dict[str, np.ndarray] = field(default_factory=dict)  # method -> label per traj


class WeightMethod(Protocol):
    """One compared method: what it needs of the pool, its jobs, and its weights."""

    @property
    def name(self) -> str: ...

    @property
    def description(self) -> str: ...

    @property
    def needs(self) -> tuple[str, ...]: ...  # methods whose results its jobs are made from

    @property
    def role(self) -> Role: ...

    @property
    def paper_name(self) -> str: ...

    def check(self, demos: Demonstrations) -> None: ...

    def jobs(self, run: WeightRun, done: dict[str, list]) -> list: ...

    def assemble(self, run: WeightRun, results: list) -> Weights: ...


def uniform_groups(demos: Demonstrations) -> np.ndarray:
    """Every trajectory in group 0."""
    return np.zeros(demos.n_trajectories, dtype=np.int32)
