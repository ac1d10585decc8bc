"""Scenarios: where the demonstration pool and the target environment come from.

``driving`` and ``panda`` have handmade rule demonstrators; ``hopper``, ``walker2d`` and
``halfcheetah`` have one RL expert per source dynamics (``oodil.experts``). Each scenario reads
its own block of params.yaml (``params[params["scenario"]]``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from gymnasium.vector import VectorEnv

from oodil.data.demos import Demonstrations
from oodil.envs import driving_world
from oodil.envs.mujoco_dynamics import ENV_IDS
from oodil.scenarios.driving import DrivingScenario
from oodil.scenarios.mujoco import MujocoScenario
from oodil.scenarios.panda import PandaScenario

SCENARIOS = ("driving", *ENV_IDS, "panda")
RULE_SCENARIOS = (DrivingScenario, PandaScenario)  # demonstrators are handmade rules
PANDA_OBS_DIM = 6  # end-effector xyz, box xyz
EXPERTS_DIR = Path("data/models/experts")
# Observation sizes of the v5 envs without the x-position (one more with it).
MUJOCO_OBS_DIM = {"hopper": 11, "walker2d": 17, "halfcheetah": 17}


def check_scenario(name: str) -> None:
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario '{name}'; choose one of {', '.join(SCENARIOS)}")


def obs_dim(params: dict) -> int:
    """Observation size of the configured scenario's target environment."""
    name = params["scenario"]
    check_scenario(name)
    if name == "driving":
        return driving_world.OBS_DIM
    if name == "panda":
        return PANDA_OBS_DIM
    return MUJOCO_OBS_DIM[name] + int(bool(params[name]["include_x"]))


def build(params: dict) -> DrivingScenario | MujocoScenario | PandaScenario:
    name = params["scenario"]
    check_scenario(name)
    fraction = float(params["demos"]["fraction"])
    if name == "driving":
        return DrivingScenario.from_params(params[name], fraction=fraction)
    if name == "panda":
        return PandaScenario.from_params(params[name], fraction=fraction)
    return MujocoScenario.from_params(name, params[name], fraction=fraction)


def composition(params: dict) -> dict[str, float] | None:
    """How much each source contributes, as configured (the paper's Tables 2-4 vary this):
    trajectories per source for MuJoCo, interaction steps per source for Driving and Panda;
    None for an imported dataset."""
    if params["demos"].get("path"):
        return None
    name = params["scenario"]
    check_scenario(name)
    block = params[name]
    if name in ("driving", "panda"):
        return {src: float(cfg["steps"]) for src, cfg in block["sources"].items()}
    return {src: float(block["trajectories"][src]) for src in block["sources"]}


def source_names(params: dict) -> list[str]:
    return [s.name for s in build(params).sources]


def generate_demos(params: dict, on_steps: Callable[[int], None] | None = None,
                   experts_dir: str | Path = EXPERTS_DIR) -> tuple[Demonstrations, dict]:
    """Generate the scenario's pool; returns (demos, description of the dynamics per source)."""
    scenario = build(params)
    seed = int(params["seed"])
    if isinstance(scenario, RULE_SCENARIOS):
        return scenario.generate(seed, on_steps=on_steps), scenario.describe()
    demos, returns = scenario.generate(seed, experts_dir, on_steps=on_steps)
    description = scenario.describe()
    for name, summary in returns.items():
        description["sources"][name]["demo_return"] = summary
    return demos, description


def total_steps(params: dict) -> int:
    scenario = build(params)
    if isinstance(scenario, RULE_SCENARIOS):
        return sum(s.steps for s in scenario.sources)
    return scenario.total_steps


def make_demos(params: dict, on_steps: Callable[[int], None] | None = None,
               experts_dir: str | Path = EXPERTS_DIR) -> tuple[Demonstrations, dict]:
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
        demos = read_demos(user_path, obs_dim=obs_dim(params), min_length=min_length)
        demos.metadata.setdefault("oodil.scenario", name)
        dynamics: dict = {}
        origin = {"imported_from": str(user_path),
                  "sha256": hashlib.sha256(Path(user_path).read_bytes()).hexdigest()}
    else:
        demos, description = generate_demos(params, on_steps=on_steps, experts_dir=experts_dir)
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
    include_x: bool = False

    def make(self, n: int) -> VectorEnv:
        if self.scenario == "driving":
            from oodil.envs import DrivingVectorEnv

            return DrivingVectorEnv(n, obstacles=tuple(self.dynamics["obstacles"]),
                                    speed=float(self.dynamics["speed"]),
                                    max_episode_steps=self.max_episode_steps)
        if self.scenario == "panda":
            from oodil.envs.panda import PandaVectorEnv

            return PandaVectorEnv(n, tuple(self.dynamics["disabled"]), self.max_episode_steps)
        from oodil.envs.mujoco_vector import MujocoVectorEnv

        return MujocoVectorEnv(n, self.scenario, self.dynamics, self.include_x,
                               self.max_episode_steps)


def target_env(params: dict, max_episode_steps: int | None = None) -> TargetEnv:
    """The imitator's environment of the configured scenario (its time limit by default)."""
    name = params["scenario"]
    check_scenario(name)
    block = params[name]
    steps = block["max_episode_steps"] if max_episode_steps is None else max_episode_steps
    return TargetEnv(name, dict(block["target"]), int(steps), bool(block.get("include_x", False)))
