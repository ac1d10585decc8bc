"""Scenarios: where the demonstration pool and the target environment come from.

``REGISTRY`` maps each scenario name to the builder of its `Scenario` (``oodil.scenarios.base``)
from its own block of params.yaml (``params[params["scenario"]]``): every module of this
package that defines ``BUILDERS`` adds its own, so a new scenario is one module (and its conf
file). ``driving`` and ``panda`` have handmade rule demonstrators; ``hopper``, ``walker2d`` and
``halfcheetah`` one TRPO expert per source dynamics (``oodil.scenarios.experts``); ``gym`` any
gymnasium env with an SB3 expert per source. The functions below are what the stages call.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from pathlib import Path

from oodil.data.demos import Demonstrations
from oodil.data.names import check_path_names
from oodil.runtime import paths
from oodil.scenarios.base import Scenario, TargetEnv

__all__ = ["REGISTRY", "SCENARIOS", "Scenario", "TargetEnv", "build", "composition",
           "make_demos", "obs_dim", "source_names", "target_env", "total_steps"]


SHARED = ("base", "experts", "figures", "saved_experts")  # no scenario in them


def _registry() -> dict[str, Callable[[dict, float], Scenario]]:
    """name -> (its params.yaml block, demos.fraction) -> Scenario, from every module here but
    the shared ones (which the scenarios import when they need them: SB3, matplotlib)."""
    found: dict[str, Callable[[dict, float], Scenario]] = {}
    for module in sorted(m.name for m in pkgutil.iter_modules(__path__) if m.name not in SHARED):
        builders = getattr(importlib.import_module(f"{__name__}.{module}"), "BUILDERS", {})
        clash = set(builders) & set(found)
        if clash:
            raise RuntimeError(f"scenario names {sorted(clash)} are defined twice")
        found.update(builders)
    return found


REGISTRY = _registry()
SCENARIOS = tuple(REGISTRY)


def check_scenario(name: str) -> None:
    if name not in REGISTRY:
        raise ValueError(f"unknown scenario '{name}'; choose one of {', '.join(SCENARIOS)}")


def build(params: dict, fraction: float | None = None) -> Scenario:
    """The configured scenario; its sources scaled by ``demos.fraction`` unless ``fraction``
    is given. Source names become expert folders, so each must be a safe path name."""
    name = params["scenario"]
    check_scenario(name)
    if fraction is None:
        fraction = float(params["demos"]["fraction"])
    scenario = REGISTRY[name](params[name], fraction)
    check_path_names([s.name for s in scenario.sources], f"{name}: source name")
    return scenario


def obs_dim(params: dict) -> int:
    """Observation size of the configured scenario's target environment."""
    return build(params, fraction=1.0).obs_dim


def composition(params: dict) -> dict[str, float] | None:
    """How much each source contributes, as configured (before ``demos.fraction``); None for
    an imported dataset."""
    if params["demos"].get("path"):
        return None
    return build(params, fraction=1.0).composition()


def label(params: dict) -> str:
    """The scenario's name in reports: ``<scenario>/<variant>`` for a variant of the paper's
    setting (its block's ``variant``), else the scenario."""
    name = params["scenario"]
    variant = (params.get(name) or {}).get("variant")
    return f"{name}/{variant}" if variant else name


def source_names(params: dict) -> list[str]:
    return [s.name for s in build(params).sources]


def total_steps(params: dict) -> int:
    return build(params).total_steps()


def target_env(params: dict, max_episode_steps: int | None = None) -> TargetEnv:
    """The imitator's environment of the configured scenario (its time limit by default)."""
    return build(params, fraction=1.0).target_env(max_episode_steps)


def read_user_demos(path: str, obs_dim: int, min_length: int) -> Demonstrations:
    """``demos.path``: a Parquet file, or a Minari dataset (its folder or
    ``minari:<dataset id>`` in the local store), validated against the contract."""
    from oodil.data.demos import read_demos
    from oodil.data.minari_datasets import is_minari_dataset, read_minari

    if is_minari_dataset(path):
        return read_minari(path, obs_dim=obs_dim, min_length=min_length)
    return read_demos(path, obs_dim=obs_dim, min_length=min_length)


def user_demos_sha256(path: str) -> str:
    """The content digest of ``demos.path``: its file or folder, or a Minari id's dataset."""
    from oodil.data.digest import content_sha256
    from oodil.data.minari_datasets import PREFIX, open_dataset

    if path.startswith(PREFIX):
        return content_sha256(open_dataset(path).storage.data_path)
    return content_sha256(path)


def make_demos(params: dict, on_steps: Callable[[int], None] | None = None,
               experts_dir: str | Path = paths.EXPERTS) -> tuple[Demonstrations, dict]:
    """The pool for the demos stage: the user's file (validated) if ``demos.path`` is set, else
    the scenario's generated demonstrations. Returns (demos, sources.json content)."""
    from oodil.data.demos import demo_summary

    name = params["scenario"]
    scenario = build(params)
    min_length = int(params["cluster"]["sub_length"])
    user_path = params["demos"].get("path")
    if user_path:
        demos = read_user_demos(str(user_path), scenario.obs_dim, min_length)
        demos.metadata.setdefault("oodil.scenario", name)
        dynamics: dict = {}
        origin = {"imported_from": str(user_path), "sha256": user_demos_sha256(str(user_path))}
    else:
        demos, description = scenario.generate(int(params["seed"]), Path(experts_dir),
                                               on_steps=on_steps, min_length=min_length)
        dynamics = description["sources"]
        origin = {"generated": True, "seed": int(params["seed"]),
                  "fraction": float(params["demos"]["fraction"]),
                  "target": description["target"]}
    sources = {}
    for row in demo_summary(demos):
        src = row.pop("source")
        sources[src] = {**dynamics.get(src, {}), **row}
    info = {"scenario": name, **origin, "obs_dim": demos.obs_dim,
            "trajectories": demos.n_trajectories, "steps": demos.n_transitions,
            "sources": sources}
    return demos, info
