"""The Driving scenario: rule-based demonstrators for each source dynamics, and the demo pool.

A demonstrator is a handmade rule, as in the paper: pick the gap of *its own* obstacles nearest
to the start, choose a crossing point inside it at random, and steer through three waypoints
(below the gap, above the gap, the goal line). The paper's rule steers with a proportional
heading controller; a source may instead use pure pursuit, and its own steering noise
(``controller``, ``gain``, ``noise`` in its params). Only episodes that succeed in the
demonstrator's own dynamics are kept, as for any expert.

Each kept trajectory is flagged ``transferable`` by ``path_is_transferable`` against the target's
dynamics: computed from the states, never guessed from the source's name.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from oodil.data.demos import Demonstrations
from oodil.envs import driving_world as world
from oodil.envs import exact_math
from oodil.envs.driving_world import DrivingDynamics
from oodil.scenarios.base import (
    EVAL_SEED,
    StepsPerSource,
    check_fraction,
    check_keys,
    demo_amount,
    find_source,
)

if TYPE_CHECKING:
    from gymnasium.vector import VectorEnv

    from oodil.config.settings import ExpertConfig

GAP_MARGIN = 1.5  # keep the crossing point this far from the gap's edges
APPROACH_BELOW = 6.0  # first waypoint this far below the obstacles
EXIT_ABOVE = 1.0  # second waypoint this far above them
HEADING_GAIN = 1.5  # steering command per radian of heading error
STEER_NOISE = 0.1  # std of the Gaussian noise added to every steering command
PURSUIT_LOOKAHEAD = (2.0, 10.0)  # pure pursuit: the look-ahead distance, clipped to this range
CONTROLLERS = ("heading", "pursuit")
SOURCE_KEYS = {"name", "obstacles", "speed", "steps", "controller", "gain", "noise"}
BATCH_CARS = 512


@dataclass(frozen=True)
class Demonstrator:
    """How a rule steers towards its waypoints.

    ``heading``: steering = gain x heading error (the paper's rule). ``pursuit``: the pure-
    pursuit angle atan(2 L sin(error) / d) of a bicycle of wheelbase L at look-ahead d (the
    distance to the waypoint, clipped to ``PURSUIT_LOOKAHEAD``), times gain. Gaussian noise of
    std ``noise`` is added to every command."""

    controller: str = "heading"
    gain: float = HEADING_GAIN
    noise: float = STEER_NOISE

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLERS:
            raise ValueError(f"driving demonstrator controller must be one of "
                             f"{', '.join(CONTROLLERS)}, got {self.controller!r}")
        if self.gain <= 0 or self.noise < 0:
            raise ValueError(f"driving demonstrator needs gain > 0 and noise >= 0, got gain "
                             f"{self.gain}, noise {self.noise}")

    @classmethod
    def from_dict(cls, d: dict) -> Demonstrator:
        return cls(controller=str(d.get("controller", "heading")),
                   gain=float(d.get("gain", HEADING_GAIN)),
                   noise=float(d.get("noise", STEER_NOISE)))

    def to_dict(self) -> dict:
        return {"controller": self.controller, "gain": self.gain, "noise": self.noise}

    def steering(self, state: np.ndarray, target: np.ndarray) -> np.ndarray:
        """The steering command (before noise and the clip to [-1, 1]) of cars ``state`` heading
        to ``target``."""
        dx, dy = target[:, 0] - state[:, 0], target[:, 1] - state[:, 1]
        error = world.wrap_angle(exact_math.arctan2(dy, dx) - state[:, 2])
        if self.controller == "heading":
            return self.gain * error
        lookahead = np.clip(exact_math.hypot(dx, dy), *PURSUIT_LOOKAHEAD)
        angle = exact_math.arctan(2 * (world.LR + world.LF) * exact_math.sin(error)
                                 / lookahead)
        return self.gain * angle / world.MAX_STEER


@dataclass(frozen=True)
class DrivingSource:
    """One demonstrator: its dynamics, its rule and how many interaction steps it contributes."""

    name: str
    dynamics: DrivingDynamics
    steps: int
    demonstrator: Demonstrator = Demonstrator()


def source_name(dynamics: DrivingDynamics) -> str:
    w1, w2 = dynamics.obstacle_widths
    name = f"obstacles_{w1:g}_{w2:g}_speed_{dynamics.speed:g}"
    return name.replace(".", "p")  # DVC reads '.' in a params key as a level


def _crossing_points(dynamics: DrivingDynamics, start_x: np.ndarray,
                     rng: np.random.Generator) -> np.ndarray:
    """The rule's choice per car: the gap nearest the start, a random x inside it."""
    gaps = [(lo, hi) for lo, hi in dynamics.gaps() if hi - lo > 2 * GAP_MARGIN]
    if not gaps:
        raise ValueError(f"obstacles {dynamics.obstacle_widths} leave no gap to drive through")
    centres = np.array([(lo + hi) / 2 for lo, hi in gaps])
    choice = np.abs(start_x[:, None] - centres[None, :]).argmin(axis=1)
    lo = np.array([g[0] for g in gaps])[choice] + GAP_MARGIN
    hi = np.array([g[1] for g in gaps])[choice] - GAP_MARGIN
    return rng.uniform(lo, hi)


def rollout_rule(dynamics: DrivingDynamics, n_cars: int, rng: np.random.Generator,
                 max_steps: int = world.MAX_EPISODE_STEPS,
                 demonstrator: Demonstrator = Demonstrator()
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Drive ``n_cars`` rule-based episodes at once.

    Returns (states (steps+1, n, 3), obs (steps+1, n, obs_dim), actions (steps, n),
    rewards (steps, n), lengths (n,) in transitions, success (n,)). Steps past an episode's end
    are padding.
    """
    state = np.stack([world.sample_start(rng) for _ in range(n_cars)])
    cross_x = _crossing_points(dynamics, state[:, 0], rng)
    y_lo, y_hi = world.OBSTACLE_Y
    waypoints = np.stack([
        np.stack([cross_x, np.full(n_cars, y_lo - APPROACH_BELOW)], axis=1),
        np.stack([cross_x, np.full(n_cars, y_hi + EXIT_ABOVE)], axis=1),
        np.stack([cross_x, np.full(n_cars, world.GOAL_Y + 5.0)], axis=1),
    ])  # (3, n, 2)
    stage = np.zeros(n_cars, dtype=np.int64)
    obstacles = dynamics.obstacles()
    states = [state]
    obs = [world.observe(state, world.rest_kinematics(state, dynamics.speed))]
    actions, rewards = [], []
    alive = np.ones(n_cars, dtype=bool)
    lengths = np.full(n_cars, max_steps, dtype=np.int64)
    success = np.zeros(n_cars, dtype=bool)
    cars = np.arange(n_cars)
    for step in range(max_steps):
        target = waypoints[stage, cars]
        passed = state[:, 1] >= target[:, 1] - 0.5
        stage = np.minimum(stage + passed, 2)
        target = waypoints[stage, cars]
        action = demonstrator.steering(state, target)
        action = np.clip(action + demonstrator.noise * rng.standard_normal(n_cars), -1.0, 1.0)
        state, kin = world.bicycle_step(state, action, dynamics.speed)
        reward, done = world.outcome(state, obstacles)
        states.append(state)
        obs.append(world.observe(state, kin))
        actions.append(action)
        rewards.append(reward)
        ended = alive & done
        lengths[ended] = step + 1
        success[ended] = world.reached_goal(reward[ended])
        alive &= ~done
        if not alive.any():
            break
    return (np.stack(states), np.stack(obs), np.stack(actions), np.stack(rewards), lengths,
            success)


def generate_source(source: DrivingSource, target: DrivingDynamics, rng: np.random.Generator,
                    first_traj_id: int = 0, on_steps: Callable[[int], None] | None = None,
                    min_length: int = 1) -> Demonstrations:
    """Successful rule-based demonstrations of at least ``min_length`` states from one source
    until ``source.steps`` transitions."""
    parts: list[dict[str, np.ndarray]] = []
    total = 0
    while total < source.steps:
        states, obs, actions, rewards, lengths, success = rollout_rule(
            source.dynamics, BATCH_CARS, rng, demonstrator=source.demonstrator)
        kept = success & (lengths + 1 >= min_length)
        for car in np.flatnonzero(kept):
            if total >= source.steps:
                break
            n = int(lengths[car])
            xy = states[:n + 1, car, :2]
            parts.append({
                "obs": obs[:n + 1, car], "sim_state": states[:n + 1, car],
                "action": np.append(actions[:n, car], np.nan)[:, None].astype(np.float32),
                "reward": np.append(rewards[:n, car], np.nan).astype(np.float32),
                "transferable": np.array(world.path_is_transferable(xy, target)),
            })
            if on_steps is not None:
                on_steps(min(n, source.steps - total))
            total += n
        if not kept.any():
            raise RuntimeError(f"the rule for source {source.name} never reaches the goal in "
                               f"an episode of at least {min_length} states")
    return Demonstrations.from_episodes(parts, source.name, first_traj_id)


def generate_pool(sources: list[DrivingSource], target: DrivingDynamics, seed: int,
                  on_steps: Callable[[int], None] | None = None,
                  min_length: int = 1) -> Demonstrations:
    """The multimodal demonstration pool: every source in turn, traj_ids consecutive."""
    parts: list[Demonstrations] = []
    next_id = 0
    for i, source in enumerate(sources):
        rng = np.random.default_rng([seed, i])
        part = generate_source(source, target, rng, first_traj_id=next_id, on_steps=on_steps,
                               min_length=min_length)
        next_id += part.n_trajectories
        parts.append(part)
    return Demonstrations.concatenate(parts)


@dataclass(frozen=True)
class DrivingTarget:
    """The target car's environment (obstacle gap and speed), as a picklable recipe."""

    dynamics: DrivingDynamics
    max_episode_steps: int

    def make(self, n: int) -> VectorEnv:
        from oodil.envs import DrivingVectorEnv

        return DrivingVectorEnv(n, obstacles=self.dynamics.obstacle_widths,
                                speed=self.dynamics.speed,
                                max_episode_steps=self.max_episode_steps)


START_BAND_NAMES = ("left", "middle", "right")  # world.START_BANDS, by x


@dataclass(frozen=True)
class DrivingScenario(StepsPerSource):
    """The paper's Driving setting: one target car and the demonstrators of the pool."""

    target: DrivingDynamics
    sources: tuple[DrivingSource, ...]
    max_episode_steps: int = 700
    name: str = "driving"

    @classmethod
    def from_params(cls, p: dict, fraction: float = 1.0) -> DrivingScenario:
        """From the ``driving`` block of params.yaml; ``fraction`` scales every source's steps."""
        check_fraction(fraction)
        check_keys(p, {"target", "sources", "max_episode_steps"}, "driving")
        sources = []
        named = (p["sources"].items() if isinstance(p["sources"], dict)
                 else ((s.get("name"), s) for s in p["sources"]))
        for name, s in named:
            unknown = sorted(set(s) - SOURCE_KEYS)
            if unknown:
                raise ValueError(f"driving.sources.{name}: unknown setting(s) "
                                 f"{', '.join(unknown)}; allowed: {', '.join(sorted(SOURCE_KEYS))}")
            dyn = DrivingDynamics.from_dict(s)
            sources.append(DrivingSource(name=name or source_name(dyn), dynamics=dyn,
                                         steps=demo_amount(s["steps"], fraction,
                                                             f"driving.sources.{name}.steps"),
                                         demonstrator=Demonstrator.from_dict(s)))
        return cls(target=DrivingDynamics.from_dict(p["target"]), sources=tuple(sources),
                   max_episode_steps=int(p.get("max_episode_steps", 700)))

    @property
    def obs_dim(self) -> int:
        return world.OBS_DIM

    def source(self, name: str) -> DrivingSource:
        return find_source(self.sources, name, "driving")

    def target_env(self, max_episode_steps: int | None = None) -> DrivingTarget:
        return DrivingTarget(self.target, self.max_episode_steps if max_episode_steps is None
                             else max_episode_steps)

    def generate(self, seed: int, experts_dir: Path | None = None,
                 on_steps: Callable[[int], None] | None = None, min_length: int = 1
                 ) -> tuple[Demonstrations, dict]:
        """The rule demonstrations of every source (no experts to read)."""
        demos = generate_pool(list(self.sources), self.target, seed, on_steps=on_steps,
                              min_length=min_length)
        demos.metadata.update({"oodil.scenario": "driving", "oodil.env_id": "oodil/Driving-v0",
                               "oodil.obs_names": ",".join(world.OBS_NAMES)})
        return demos, self.describe()

    def describe(self) -> dict:
        return {"target": self.target.to_dict(),
                "sources": {s.name: {**s.dynamics.to_dict(), **s.demonstrator.to_dict(),
                                     "requested_steps": s.steps}
                            for s in self.sources}}

    expert_files = ()  # a rule: nothing saved

    def demonstrator_record(self, name: str, cfg: ExpertConfig, seed: int | None) -> dict:
        """expert.json's description of source ``name``'s rule, without its evaluation."""
        source = self.source(name)
        return {"source": name, "kind": "rule", **source.dynamics.to_dict(),
                **source.demonstrator.to_dict()}

    def train_demonstrator(self, name: str, cfg: ExpertConfig, seed: int, out: Path) -> dict:
        """Nothing to train: the rule, evaluated on its own dynamics."""
        return {**self.demonstrator_record(name, cfg, seed),
                "evaluation": evaluate_rule(self.source(name), cfg.eval_episodes,
                                            EVAL_SEED + seed)}

    def plot_demos(self, demos: Demonstrations, path: Path) -> None:
        from oodil.scenarios.figures import plot_driving_demos

        plot_driving_demos(demos, self.target, path)

    def start_groups(self, demos: Demonstrations) -> np.ndarray | None:
        """Per trajectory: the start band (left, middle, right) nearest its first sim_state's
        x; None without sim_state."""
        if demos.sim_state is None:
            return None
        return np.array(START_BAND_NAMES)[world.start_band(demos.sim_state[demos.offsets[:-1], 0])]

    def plot_weights(self, demos: Demonstrations, traj_weight: dict[str, np.ndarray],
                     path: Path) -> None:
        """The paths coloured by weight, one panel per method (constant ones left out)."""
        from oodil.scenarios.figures import plot_driving_weights

        shown = {m: w for m, w in traj_weight.items() if np.ptp(w) > 0} or traj_weight
        plot_driving_weights(demos, shown, self.target, path)


def evaluate_rule(source: DrivingSource, episodes: int, seed: int) -> dict:
    """The rule demonstrator on its own dynamics: return and success over ``episodes`` (all
    episodes, the failed ones too, before the demos stage keeps only the successful)."""
    from oodil.scenarios.experts import return_summary

    _, _, _, rewards, lengths, success = rollout_rule(
        source.dynamics, episodes, np.random.default_rng(seed),
        demonstrator=source.demonstrator)
    steps = np.arange(rewards.shape[0])[:, None] < lengths[None, :]
    returns = (rewards * steps).sum(axis=0)
    return {**return_summary(returns, lengths), "success_rate": round(float(success.mean()), 4)}


BUILDERS = {"driving": DrivingScenario.from_params}  # this module's scenarios (oodil.scenarios)
