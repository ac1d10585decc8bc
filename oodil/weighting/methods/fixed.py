"""Weights without jobs: ``naive_gail`` weighs every transition 1 (plain GAIL on the whole pool,
the paper's GAIL column) and ``oracle`` weighs by the `transferable` label, an upper bound no
user has."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights
from oodil.weighting.method import Role, WeightRun, uniform_groups


@dataclass(frozen=True)
class Fixed:
    """A weight per trajectory computed from the pool alone."""

    name: str
    description: str
    weight: Callable[[Demonstrations], np.ndarray]  # per trajectory
    groups: Callable[[Demonstrations], np.ndarray]
    role: Role = ""
    paper_name: str = ""
    needs: tuple[str, ...] = ()

    def check(self, demos: Demonstrations) -> None:
        self.weight(demos)

    def jobs(self, run: WeightRun, done: dict[str, list]) -> list:
        return []

    def assemble(self, run: WeightRun, results: list) -> Weights:
        _, traj = run.demos.transition_index()
        return Weights.for_demos(run.demos, self.weight(run.demos)[traj],
                                 self.groups(run.demos))


def ones(demos: Demonstrations) -> np.ndarray:
    return np.ones(demos.n_trajectories, dtype=np.float32)


def require_labels(demos: Demonstrations) -> np.ndarray:
    if demos.transferable is None:
        raise ValueError("method 'oracle' needs the demonstrations' `transferable` labels, "
                         "and this pool has none")
    return demos.transferable


METHODS = (
    Fixed("naive_gail", "every transition weighted 1", ones, uniform_groups, role="baseline",
          paper_name="GAIL"),
    Fixed("oracle", "weight = the `transferable` label: an upper bound no user has",
          lambda d: require_labels(d).astype(np.float32),
          lambda d: require_labels(d).astype(np.int32), role="upper_bound"),
)
