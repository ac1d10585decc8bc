"""The paper's Driving task as a gymnasium env, single and natively vectorised.

``DrivingVectorEnv`` steps N cars at once with numpy (one array op per quantity, no Python
loop over cars): the throughput that GAIL needs on a laptop CPU. ``DrivingEnv`` is the same
dynamics for one car, for users and tools that expect a plain ``gymnasium.Env``.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from oodil.envs import driving_world as world
from oodil.envs.driving_world import DrivingDynamics
from oodil.envs.seeding import per_env_seeds


def _spaces() -> tuple[gym.spaces.Box, gym.spaces.Box]:
    obs_space = gym.spaces.Box(-np.inf, np.inf, shape=(world.OBS_DIM,), dtype=np.float32)
    act_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
    return obs_space, act_space


def _start_state(rng: np.random.Generator, options: dict | None) -> np.ndarray:
    if options and options.get("state") is not None:
        state = np.asarray(options["state"], dtype=np.float64)
        if state.shape != (world.SIM_STATE_DIM,):
            raise ValueError(f"reset state must be (x, y, heading), got shape {state.shape}")
        return state.copy()
    return world.sample_start(rng)


class DrivingEnv(gym.Env):
    """One car. ``reset(options={"state": (x, y, heading)})`` resets to a stored sim_state."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, obstacles: tuple[float, float] = (0.4, 0.25), speed: float = 1.0,
                 max_episode_steps: int = world.MAX_EPISODE_STEPS,
                 render_mode: str | None = None) -> None:
        self.dynamics = DrivingDynamics(tuple(obstacles), float(speed))
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.observation_space, self.action_space = _spaces()
        self._obstacles = self.dynamics.obstacles()
        self._state = np.zeros((1, world.SIM_STATE_DIM))
        self._steps = 0
        self._trail: list[np.ndarray] = []

    @property
    def sim_state(self) -> np.ndarray:
        return self._state[0].copy()

    def reset(self, *, seed: int | None = None, options: dict | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self._state = _start_state(self.np_random, options)[None, :]
        self._steps = 0
        self._trail = [self._state[0, :2].copy()]
        obs = world.observe(self._state, world.rest_kinematics(self._state, self.dynamics.speed))
        return obs[0], {"sim_state": self.sim_state}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float64).reshape(1)
        self._state, kin = world.bicycle_step(self._state, a, self.dynamics.speed)
        reward, terminated = world.outcome(self._state, self._obstacles)
        self._steps += 1
        truncated = bool(self._steps >= self.max_episode_steps and not terminated[0])
        self._trail.append(self._state[0, :2].copy())
        info = {"sim_state": self.sim_state,
                "success": bool(world.reached_goal(reward)[0])}
        return (world.observe(self._state, kin)[0], float(reward[0]), bool(terminated[0]),
                truncated, info)

    def render(self) -> np.ndarray:
        return render_map(self.dynamics, [np.array(self._trail)], car=self._state[0])


class DrivingVectorEnv(VectorEnv):
    """N independent cars stepped together with numpy; same-step autoreset.

    When a car's episode ends, ``infos["final_obs"]`` (masked by ``infos["_final_obs"]``) holds
    its last observation and the returned observation is already the next episode's first, the
    convention SB3 expects. Seeding with an int ``seed`` gives car i the stream of a single
    ``DrivingEnv`` reset with ``seed + i``, so the two are interchangeable step for step.
    """

    metadata: ClassVar[dict] = {"autoreset_mode": AutoresetMode.SAME_STEP,
                                "render_modes": ["rgb_array"]}

    def __init__(self, num_envs: int, obstacles: tuple[float, float] = (0.4, 0.25),
                 speed: float = 1.0, max_episode_steps: int = world.MAX_EPISODE_STEPS,
                 render_mode: str | None = None) -> None:
        self.num_envs = int(num_envs)
        self.dynamics = DrivingDynamics(tuple(obstacles), float(speed))
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.single_observation_space, self.single_action_space = _spaces()
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space,
                                                              self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self._obstacles = self.dynamics.obstacles()
        self._rngs = [np.random.default_rng(i) for i in range(self.num_envs)]
        self.state = np.zeros((self.num_envs, world.SIM_STATE_DIM))
        self.steps = np.zeros(self.num_envs, dtype=np.int64)

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None:
            self._rngs = [np.random.default_rng(s) for s in per_env_seeds(seed, self.num_envs)]
        states = (options or {}).get("states")
        if states is not None:
            self.state = np.array(states, dtype=np.float64).reshape(self.num_envs,
                                                                      world.SIM_STATE_DIM)
        else:
            self.state = np.stack([world.sample_start(rng) for rng in self._rngs])
        self.steps[:] = 0
        obs = world.observe(self.state, world.rest_kinematics(self.state, self.dynamics.speed))
        return obs, {}

    def sim_states(self) -> np.ndarray:
        """(num_envs, 3) x, y, heading of every car: what ``reset_to`` takes back."""
        return self.state.copy()

    def reset_to(self, indices: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Put cars ``indices`` at stored sim_states (a new episode each); their observations."""
        idx = np.asarray(indices, dtype=np.int64)
        fresh = np.asarray(states, dtype=np.float64).reshape(len(idx), world.SIM_STATE_DIM)
        self.state[idx] = fresh
        self.steps[idx] = 0
        return world.observe(fresh, world.rest_kinematics(fresh, self.dynamics.speed))

    def step(self, actions: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs)
        self.state, kin = world.bicycle_step(self.state, a, self.dynamics.speed)
        reward, terminated = world.outcome(self.state, self._obstacles)
        self.steps += 1
        truncated = (self.steps >= self.max_episode_steps) & ~terminated
        obs = world.observe(self.state, kin)
        infos: dict[str, Any] = {}
        done = terminated | truncated
        if done.any():
            idx = np.flatnonzero(done)
            infos["final_obs"] = obs.copy()
            infos["_final_obs"] = done.copy()
            infos["success"] = world.reached_goal(reward)
            infos["_success"] = done.copy()
            fresh = np.stack([world.sample_start(self._rngs[i]) for i in idx])
            self.state[idx] = fresh
            self.steps[idx] = 0
            obs[idx] = world.observe(fresh, world.rest_kinematics(fresh, self.dynamics.speed))
        return obs, reward.astype(np.float32), terminated, truncated, infos

    def render(self) -> np.ndarray:
        return render_map(self.dynamics, [], cars=self.state)


_COLOURS = {"background": (245, 245, 240), "obstacle": (90, 90, 90), "goal": (40, 160, 60),
            "path": (40, 90, 200), "car": (220, 40, 40)}


def render_map(dynamics: DrivingDynamics, paths: list[np.ndarray], car: np.ndarray | None = None,
               cars: np.ndarray | None = None, scale: int = 5) -> np.ndarray:
    """RGB picture of the world (y up): obstacles, goal line, paths (world xy) and cars."""
    h, w = int(world.HEIGHT * scale), int(world.WIDTH * scale)
    img = np.empty((h, w, 3), dtype=np.uint8)
    img[:] = _COLOURS["background"]

    def px(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        col = np.clip((np.asarray(x) * scale).astype(int), 0, w - 1)
        row = np.clip(((world.HEIGHT - np.asarray(y)) * scale).astype(int), 0, h - 1)
        return row, col

    for x_lo, x_hi, y_lo, y_hi in dynamics.obstacles():
        r0, c0 = px(x_lo, y_hi)
        r1, c1 = px(x_hi, y_lo)
        img[r0:r1 + 1, c0:c1 + 1] = _COLOURS["obstacle"]
    row, _ = px(0.0, world.GOAL_Y)
    img[max(row - 1, 0):row + 1, :] = _COLOURS["goal"]
    for path in paths:
        if len(path):
            r, c = px(path[:, 0], path[:, 1])
            img[r, c] = _COLOURS["path"]
    points = [car] if car is not None else []
    if cars is not None:
        points.extend(cars)
    for p in points:
        r, c = px(p[0], p[1])
        img[max(r - 2, 0):r + 3, max(c - 2, 0):c + 3] = _COLOURS["car"]
    return img
