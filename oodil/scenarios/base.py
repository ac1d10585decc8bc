"""What every scenario provides: the `Scenario` protocol the stages call (its target is a
`TargetEnv` of ``oodil.envs.target``), and looking a source up by name.

A scenario is one module under ``oodil/scenarios`` and one entry of ``REGISTRY``
(``oodil/scenarios/__init__.py``); the stages never ask which scenario they run.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from math import isfinite
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple, Protocol, TypeVar

import numpy as np

from oodil.envs.target import TargetEnv

if TYPE_CHECKING:
    from oodil.config.settings import ExpertConfig
    from oodil.data.demos import Demonstrations

EVAL_SEED = 900_000  # demonstrators' evaluation episodes use seeds apart from the demos'


class Named(Protocol):
    name: str


class Rollouts(NamedTuple):
    """A demonstrator's episodes, the true return of each, and how many episodes shorter
    than the minimum length were rolled again in their place."""

    demos: Demonstrations
    returns: np.ndarray
    rolled_again: int


def falls_too_often(source: str, rolled_again: int, kept: int, n: int,
                    min_length: int) -> RuntimeError:
    """The error for an expert whose episodes shorter than ``min_length`` states outnumber
    the ``n`` asked for (raised once ``rolled_again > n``)."""
    return RuntimeError(f"source {source}'s expert ended {rolled_again} episodes before "
                        f"{min_length} states while keeping {kept} of {n}: it falls more "
                        f"often than not")


class Scenario(Protocol):
    """A target robot and the demonstrator sources of its pool (one block of params.yaml)."""

    name: str
    sources: tuple[Named, ...]

    @property
    def obs_dim(self) -> int:
        """The target's observation size (every demonstration's too)."""
        ...

    def source(self, name: str) -> Named: ...

    def target_env(self, max_episode_steps: int | None = None) -> TargetEnv:
        """The target; its own time limit unless ``max_episode_steps`` is given."""
        ...

    def composition(self) -> dict[str, float]:
        """How much each source contributes, as configured (the paper's tables vary this)."""
        ...

    def total_steps(self) -> int:
        """Interaction steps the pool will hold (the demos stage's progress bar)."""
        ...

    def generate(self, seed: int, experts_dir: Path,
                 on_steps: Callable[[int], None] | None = None, min_length: int = 1
                 ) -> tuple[Demonstrations, dict]:
        """The pool, with ``transferable``; and its description (target, dynamics per
        source) for ``sources.json``. Every trajectory has at least ``min_length`` states: a
        demonstrator's shorter episodes are not kept and more are rolled in their place."""
        ...

    expert_files: tuple[str, ...]  # the files train_demonstrator saves beside expert.json

    def demonstrator_record(self, name: str, cfg: ExpertConfig, seed: int | None) -> dict:
        """What expert.json says of source ``name``'s demonstrator before its evaluation
        (its source, kind, dynamics, and for a trained one its seed and steps); ``seed`` None
        leaves out a seed the source does not fix itself."""
        ...

    def train_demonstrator(self, name: str, cfg: ExpertConfig, seed: int, out: Path) -> dict:
        """Make source ``name``'s demonstrator in ``out`` (train and save it, or nothing for a
        rule) and return its ``demonstrator_record`` with an ``evaluation`` on its own
        dynamics."""
        ...

    def plot_demos(self, demos: Demonstrations, path: Path) -> None: ...

    def plot_weights(self, demos: Demonstrations, traj_weight: dict[str, np.ndarray],
                     path: Path) -> None: ...


S = TypeVar("S", bound=Named)


def find_source(sources: Iterable[S], name: str, scenario: str) -> S:
    """The source called ``name``; a clear error listing the known ones otherwise."""
    sources = list(sources)
    for s in sources:
        if s.name == name:
            return s
    raise ValueError(f"no source '{name}' in {scenario}; sources: "
                     f"{', '.join(s.name for s in sources)}")


class StepsPerSource:
    """For scenarios whose sources each give interaction steps (``source.steps``): the
    composition and size of the pool."""

    sources: tuple

    def composition(self) -> dict[str, float]:
        """Interaction steps per source (before ``demos.fraction``)."""
        return {s.name: float(s.steps) for s in self.sources}

    def total_steps(self) -> int:
        return sum(s.steps for s in self.sources)


def check_keys(block: Any, allowed: set[str], where: str) -> None:
    """Refuse a block that is not a mapping, or holds keys it does not take, by dotted name."""
    if not isinstance(block, dict):
        raise ValueError(f"{where} must be a mapping")
    unknown = sorted(set(block) - allowed)
    if unknown:
        raise ValueError(f"unknown {where} settings: "
                         f"{', '.join(f'{where}.{k}' for k in unknown)}; {where} takes: "
                         f"{', '.join(sorted(allowed))}")


def check_fraction(fraction: float) -> None:
    if not 0 < fraction <= 1:
        raise ValueError(f"demos.fraction must be in (0, 1], got {fraction}")


def demo_amount(value: Any, fraction: float, where: str, whole: bool = False) -> int:
    """A source's demonstration amount (``whole``: a count of trajectories) scaled by
    ``demos.fraction`` and rounded, at least 1. A value that is not a finite number, is below 1 or
    (``whole``) is not a whole number is refused by name: a source is left out of the pool by
    removing it from ``sources``, never by an amount that would be rounded up to 1."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not isfinite(value):
        raise ValueError(f"{where} must be a finite number, got {value!r}")
    if value < 1:
        raise ValueError(f"{where} is {value!r}: a source needs at least 1 (remove it from "
                         f"the scenario's sources to leave it out of the pool)")
    if whole and value != int(value):
        raise ValueError(f"{where} must be a whole number of trajectories, got {value!r}")
    return max(1, round(float(value) * fraction))
