"""A weighting method written in one file, as a user would add one: its job, result, adapter
and name. ``shortest``: a trajectory's weight is the share of the pool's trajectories at least
as long as it (shorter paths weigh more), computed by one job."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights
from oodil.runtime.job_cache import cached_result
from oodil.weighting.method import WeightRun, uniform_groups


@cached_result
@dataclass(frozen=True)
class ShortestResult:
    method: str
    weights: np.ndarray  # per trajectory
    env_steps: int
    seconds: float

    @property
    def part(self) -> dict:
        return {}


@dataclass(frozen=True)
class ShortestJob:
    method: str
    lengths: np.ndarray

    def run(self) -> ShortestResult:
        at_least = (self.lengths[None, :] >= self.lengths[:, None]).mean(axis=1)
        return ShortestResult(self.method, at_least.astype(np.float32), 0, 0.0)


@dataclass(frozen=True)
class Shortest:
    name: str = "shortest"
    description: str = "shorter trajectories weigh more (a test's toy)"
    role: str = ""
    paper_name: str = ""
    needs: tuple[str, ...] = ()

    def check(self, demos: Demonstrations) -> None:
        pass

    def jobs(self, run: WeightRun, done: dict[str, list]) -> list:
        return [ShortestJob(self.name, np.diff(run.demos.offsets))]

    def assemble(self, run: WeightRun, results: list) -> Weights:
        (res,) = results
        _, traj = run.demos.transition_index()
        return Weights.for_demos(run.demos, res.weights[traj], uniform_groups(run.demos))


METHODS = (Shortest(),)
