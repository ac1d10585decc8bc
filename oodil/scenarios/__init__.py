"""Scenarios: where the demonstration pool and the target environment come from."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from gymnasium.vector import VectorEnv

from oodil.data.demos import Demonstrations
from oodil.envs import driving_world
from oodil.scenarios.driving import DrivingScenario

SCENARIOS = ("driving",)


def check_scenario(name: str) -> None:
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario '{name}'; choose one of {', '.join(SCENARIOS)}")


def obs_dim(name: str) -> int:
    """Observation size of the scenario's target environment."""
    check_scenario(name)
    return driving_world.OBS_DIM


def build(params: dict) -> DrivingScenario:
    name = params["scenario"]
    check_scenario(name)
    return DrivingScenario.from_params(params[name], fraction=float(params["demos"]["fraction"]))


def generate_demos(params: dict, on_steps: Callable[[int], None] | None = None
                   ) -> tuple[Demonstrations, dict]:
    """Generate the scenario's pool; returns (demos, description of the dynamics per source)."""
    scenario = build(params)
    return scenario.generate(int(params["seed"]), on_steps=on_steps), scenario.describe()


def total_steps(params: dict) -> int:
    return sum(s.steps for s in build(params).sources)


def make_demos(params: dict, on_steps: Callable[[int], None] | None = None
               ) -> tuple[Demonstrations, dict]:
    """The pool for the demos stage: the user's file (validated) if ``demos.path`` is set, else
    the scenario's generated demonstrations. Returns (demos, sources.json content)."""
    import hashlib

    from oodil.data.demos import read_demos
    from oodil.inspect import demo_summary

    name = params["scenario"]
    check_scenario(name)
    min_length = int(params["cluster"]["sub_length"])
    user_path = params["demos"].get("path")
    if user_path:
        demos = read_demos(user_path, obs_dim=obs_dim(name), min_length=min_length)
        demos.metadata.setdefault("oodil.scenario", name)
        dynamics: dict = {}
        origin = {"imported_from": str(user_path),
                  "sha256": hashlib.sha256(Path(user_path).read_bytes()).hexdigest()}
    else:
        demos, description = generate_demos(params, on_steps=on_steps)
        short = demos.lengths < min_length
        if short.any():
            raise ValueError(f"{int(short.sum())} generated trajectories are shorter than "
                             f"cluster.sub_length = {min_length} states (first traj_id "
                             f"{int(demos.traj_id[short][0])}); lower cluster.sub_length")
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


@dataclass(frozen=True)
class TargetEnv:
    """A picklable recipe for the target environment (worker processes build their own)."""

    scenario: str
    dynamics: dict
    max_episode_steps: int

    def make(self, n: int) -> VectorEnv:
        from oodil.envs import DrivingVectorEnv

        return DrivingVectorEnv(n, obstacles=tuple(self.dynamics["obstacles"]),
                                speed=float(self.dynamics["speed"]),
                                max_episode_steps=self.max_episode_steps)


def target_env(params: dict, max_episode_steps: int) -> TargetEnv:
    """The imitator's environment of the configured scenario."""
    name = params["scenario"]
    check_scenario(name)
    return TargetEnv(name, dict(params[name]["target"]), int(max_episode_steps))
