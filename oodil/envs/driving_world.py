"""The Driving world of the paper (§5.2): geometry, bicycle dynamics and rewards on arrays.

Both the single gymnasium env and the vectorised one call these functions, so the dynamics
exist exactly once. Everything works on arrays of cars (shape ``(N,)``) with numpy only.

World (from the authors' environment): 60 x 50, dt 0.1, kinematic bicycle with lr = lf = 1 at
constant speed, the action is the steering angle (normalised to [-1, 1] x ``max_steer``).
Obstacle 1 spans x in [0, w1 * 60], obstacle 2 is centred at x = 45 with width w2 * 60, both
over y in [22.5, 27.5]; the goal line is y = 42.5. Reward -1 per step, +1000 at the goal,
-1000 on collision or on leaving the world (the episode ends in all three cases).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from oodil.envs import exact_math

WIDTH = 60.0
HEIGHT = 50.0
DT = 0.1
LR = 1.0
LF = 1.0
MAX_STEER = 0.5  # radians; the action in [-1, 1] is scaled by this
OBSTACLE_Y = (22.5, 27.5)
OBSTACLE2_CENTRE_X = 45.0
GOAL_Y = 42.5
START_Y = 5.0
START_BANDS = ((0.0, 10.0), (25.0, 35.0), (50.0, 60.0))
START_HEADING_SPREAD = 0.5
MAX_EPISODE_STEPS = 1000

STEP_REWARD = -1.0
GOAL_REWARD = 1000.0
CRASH_REWARD = -1000.0

OBS_DIM = 6  # x, y normalised to [-1, 1]; vx, vy; heading; yaw rate
OBS_NAMES = ("x", "y", "vx", "vy", "heading", "yaw_rate")
SIM_STATE_DIM = 3  # x, y, heading: enough to reset a car exactly


@dataclass(frozen=True)
class DrivingDynamics:
    """What differs between demonstrators and the imitator: obstacle widths and car speed."""

    obstacle_widths: tuple[float, float] = (0.4, 0.25)
    speed: float = 1.0

    def __post_init__(self) -> None:
        w1, w2 = self.obstacle_widths
        if not (0.0 <= w1 <= 1.0 and 0.0 <= w2 <= 1.0):
            raise ValueError(f"obstacle widths must lie in [0, 1], got {self.obstacle_widths}")
        if self.speed <= 0:
            raise ValueError(f"speed must be positive, got {self.speed}")

    @classmethod
    def from_dict(cls, d: dict) -> DrivingDynamics:
        return cls(obstacle_widths=tuple(float(w) for w in d["obstacles"]),
                   speed=float(d["speed"]))

    def to_dict(self) -> dict:
        return {"obstacles": list(self.obstacle_widths), "speed": self.speed}

    def obstacles(self) -> np.ndarray:
        """Obstacle rectangles as rows (x_lo, x_hi, y_lo, y_hi)."""
        w1, w2 = self.obstacle_widths
        half2 = w2 * WIDTH / 2
        return np.array([
            [0.0, w1 * WIDTH, *OBSTACLE_Y],
            [OBSTACLE2_CENTRE_X - half2, OBSTACLE2_CENTRE_X + half2, *OBSTACLE_Y],
        ])

    def gaps(self) -> list[tuple[float, float]]:
        """Free x-intervals at obstacle height, left to right."""
        edges = sorted((lo, hi) for lo, hi, _, _ in self.obstacles() if hi > lo)
        gaps, x = [], 0.0
        for lo, hi in edges:
            if lo > x:
                gaps.append((x, lo))
            x = max(x, hi)
        if x < WIDTH:
            gaps.append((x, WIDTH))
        return gaps


def sample_start(rng: np.random.Generator) -> np.ndarray:
    """A start state (x, y, heading): a random band at the bottom, heading up +- 0.5 rad."""
    lo, hi = START_BANDS[rng.integers(len(START_BANDS))]
    x = rng.uniform(lo, hi)
    heading = np.pi / 2 + rng.uniform(-START_HEADING_SPREAD, START_HEADING_SPREAD)
    return np.array([x, START_Y, heading])


def start_band(x: np.ndarray) -> np.ndarray:
    """Index into ``START_BANDS`` of the band whose centre is nearest each start's x."""
    centres = np.array([(lo + hi) / 2 for lo, hi in START_BANDS])
    return np.abs(np.asarray(x, dtype=np.float64)[:, None] - centres).argmin(axis=1)


def wrap_angle(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def bicycle_step(state: np.ndarray, action: np.ndarray, speed: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Advance cars ``state[:, (x, y, heading)]`` by one dt; returns (new state, kinematics).

    ``kinematics`` holds (vx, vy, yaw rate) of the step just taken, the non-position part of the
    observation.
    """
    steer = np.clip(action, -1.0, 1.0) * MAX_STEER
    # slip angle beta = atan(u), u = lr / (lf + lr) tan(steer); the course heading + beta
    # by the angle-addition formulas (exact_math: the same bytes on every CPU)
    sin_steer, cos_steer = exact_math.sincos(steer)
    u = LR / (LF + LR) * (sin_steer / cos_steer)
    cos_beta = 1.0 / np.sqrt(1.0 + u * u)
    sin_beta = u * cos_beta
    sin_heading, cos_heading = exact_math.sincos(state[:, 2])
    vx = speed * (cos_heading * cos_beta - sin_heading * sin_beta)
    vy = speed * (sin_heading * cos_beta + cos_heading * sin_beta)
    yaw_rate = speed / LR * sin_beta
    new = np.empty_like(state)
    new[:, 0] = state[:, 0] + vx * DT
    new[:, 1] = state[:, 1] + vy * DT
    new[:, 2] = wrap_angle(state[:, 2] + yaw_rate * DT)
    return new, np.stack([vx, vy, yaw_rate], axis=1)


def observe(state: np.ndarray, kinematics: np.ndarray) -> np.ndarray:
    """The imitator's observation: x, y normalised to [-1, 1], vx, vy, heading, yaw rate."""
    obs = np.empty((state.shape[0], OBS_DIM), dtype=np.float32)
    obs[:, 0] = state[:, 0] / (WIDTH / 2) - 1.0
    obs[:, 1] = state[:, 1] / (HEIGHT / 2) - 1.0
    obs[:, 2] = kinematics[:, 0]
    obs[:, 3] = kinematics[:, 1]
    obs[:, 4] = state[:, 2]
    obs[:, 5] = kinematics[:, 2]
    return obs


def obs_to_xy(obs: np.ndarray) -> np.ndarray:
    """World coordinates from observations (inverse of the normalisation in ``observe``)."""
    obs = np.asarray(obs)
    return np.stack([(obs[..., 0] + 1.0) * WIDTH / 2, (obs[..., 1] + 1.0) * HEIGHT / 2], axis=-1)


def rest_kinematics(state: np.ndarray, speed: float) -> np.ndarray:
    """Kinematics of a car that has not steered yet (used at reset)."""
    sin_heading, cos_heading = exact_math.sincos(state[:, 2])
    return np.stack([speed * cos_heading, speed * sin_heading,
                     np.zeros(state.shape[0])], axis=1)


def collided(x: np.ndarray, y: np.ndarray, obstacles: np.ndarray) -> np.ndarray:
    hit = np.zeros(x.shape, dtype=bool)
    for x_lo, x_hi, y_lo, y_hi in obstacles:
        hit |= (x >= x_lo) & (x <= x_hi) & (y >= y_lo) & (y <= y_hi)
    return hit


def outcome(state: np.ndarray, obstacles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(reward, terminated) after a step: crash and leaving the world end with -1000, goal +1000."""
    x, y = state[:, 0], state[:, 1]
    crashed = collided(x, y, obstacles) | (x < 0) | (x > WIDTH) | (y < 0) | (y > HEIGHT)
    reached = (y >= GOAL_Y) & ~crashed
    reward = np.full(x.shape, STEP_REWARD)
    reward[crashed] += CRASH_REWARD
    reward[reached] += GOAL_REWARD
    return reward, crashed | reached


def reached_goal(reward: np.ndarray) -> np.ndarray:
    """Success of a finished episode, read off its last reward."""
    return reward > GOAL_REWARD / 2


def segments_hit_rectangles(p0: np.ndarray, p1: np.ndarray, rects: np.ndarray) -> np.ndarray:
    """Whether each segment p0[i] -> p1[i] touches any rectangle (Liang-Barsky clipping)."""
    hit = np.zeros(p0.shape[0], dtype=bool)
    d = p1 - p0
    for x_lo, x_hi, y_lo, y_hi in rects:
        if x_hi <= x_lo:
            continue
        t0 = np.zeros(p0.shape[0])
        t1 = np.ones(p0.shape[0])
        ok = np.ones(p0.shape[0], dtype=bool)
        for p, q in ((-d[:, 0], p0[:, 0] - x_lo), (d[:, 0], x_hi - p0[:, 0]),
                     (-d[:, 1], p0[:, 1] - y_lo), (d[:, 1], y_hi - p0[:, 1])):
            parallel = p == 0
            ok &= ~(parallel & (q < 0))
            with np.errstate(divide="ignore", invalid="ignore"):
                r = np.where(parallel, 0.0, q / np.where(parallel, 1.0, p))
            t0 = np.where(~parallel & (p < 0), np.maximum(t0, r), t0)
            t1 = np.where(~parallel & (p > 0), np.minimum(t1, r), t1)
        hit |= ok & (t0 <= t1)
    return hit


def path_is_transferable(xy: np.ndarray, target: DrivingDynamics,
                         speed_tolerance: float = 0.02) -> bool:
    """Can the target car reproduce this path? Computed from the states alone.

    The target drives at constant speed with the same steering limit as every demonstrator, so
    a path is reproducible exactly when (1) it is travelled at the target's speed (each step
    covers ``speed * dt``), (2) no segment of it touches the target's obstacles, (3) it stays in
    the world and (4) it reaches the goal line.
    """
    xy = np.asarray(xy, dtype=np.float64)
    if xy.shape[0] < 2:
        return False
    steps = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    if np.abs(steps / DT - target.speed).max() > speed_tolerance * target.speed:
        return False
    if (xy[:, 0] < 0).any() or (xy[:, 0] > WIDTH).any() or (xy[:, 1] < 0).any() or \
            (xy[:, 1] > HEIGHT).any():
        return False
    if segments_hit_rectangles(xy[:-1], xy[1:], target.obstacles()).any():
        return False
    return bool(xy[-1, 1] >= GOAL_Y)
