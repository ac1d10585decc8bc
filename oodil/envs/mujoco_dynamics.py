"""The paper's MuJoCo settings (§5.1): gymnasium v5 envs with changed dynamics.

Dynamics are changed on the compiled model, so every step of the simulator sees them: Hopper's
gravity (``model.opt.gravity``), Walker2d's foot friction (sliding friction of both foot geoms,
the paper's values used as they are; the stock model has 1.9), HalfCheetah's leg force factors
(γf, γb) scaling the gears of the front and back leg actuators. A robot may also fall once its
torso tips past ``max_pitch``: its episodes end there, in training, evaluation and
demonstrations alike, as a Hopper's end when it falls. ``reset(options={"state":
sim_state})`` puts the simulator in a stored state (qpos ‖ qvel), for reset-to-state baselines.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

ENV_IDS = {"hopper": "Hopper-v5", "walker2d": "Walker2d-v5", "halfcheetah": "HalfCheetah-v5"}
WALKER_FEET = ("foot_geom", "foot_left_geom")
CHEETAH_FRONT = ("fthigh", "fshin", "ffoot")
CHEETAH_BACK = ("bthigh", "bshin", "bfoot")


@dataclass(frozen=True)
class MujocoDynamics:
    """One robot's dynamics: set exactly the field its scenario varies."""

    scenario: str
    gravity: float | None = None  # hopper: magnitude, pointing down
    foot_friction: float | None = None  # walker2d
    leg_force: tuple[float, float] | None = None  # halfcheetah: (front, back) gear factors
    max_pitch: float | None = None  # rad: fallen once |torso pitch| exceeds it (None: never)

    def __post_init__(self) -> None:
        if self.scenario not in ENV_IDS:
            raise ValueError(f"unknown MuJoCo scenario '{self.scenario}'; "
                             f"choose one of {', '.join(ENV_IDS)}")
        if self.max_pitch is not None and not self.max_pitch > 0:
            raise ValueError(f"max_pitch must be an angle > 0 (rad), got {self.max_pitch}")

    @classmethod
    def from_dict(cls, scenario: str, d: dict) -> MujocoDynamics:
        leg, pitch = d.get("leg_force"), d.get("max_pitch")
        return cls(scenario, gravity=d.get("gravity"), foot_friction=d.get("foot_friction"),
                   leg_force=None if leg is None else (float(leg[0]), float(leg[1])),
                   max_pitch=None if pitch is None else float(pitch))

    def tipped(self, pitch: np.ndarray) -> np.ndarray:
        """Whether a torso pitch (qpos[2], rad) is past ``max_pitch``: the robot has fallen."""
        pitch = np.asarray(pitch)
        if self.max_pitch is None:
            return np.zeros(pitch.shape, dtype=bool)
        return np.abs(pitch) > self.max_pitch


def _ids(model: mujoco.MjModel, kind: mujoco.mjtObj, names: tuple[str, ...]) -> list[int]:
    ids = [mujoco.mj_name2id(model, kind, n) for n in names]
    if min(ids) < 0:
        raise RuntimeError(f"the model lacks one of {names}")
    return ids


def apply_dynamics(model: mujoco.MjModel, dyn: MujocoDynamics) -> None:
    """Change the compiled model in place (gears are scaled from their current values)."""
    if dyn.gravity is not None:
        model.opt.gravity[:] = (0.0, 0.0, -float(dyn.gravity))
    if dyn.foot_friction is not None:
        for g in _ids(model, mujoco.mjtObj.mjOBJ_GEOM, WALKER_FEET):
            model.geom_friction[g, 0] = float(dyn.foot_friction)
    if dyn.leg_force is not None:
        front, back = dyn.leg_force
        for a in _ids(model, mujoco.mjtObj.mjOBJ_ACTUATOR, CHEETAH_FRONT):
            model.actuator_gear[a, 0] *= front
        for a in _ids(model, mujoco.mjtObj.mjOBJ_ACTUATOR, CHEETAH_BACK):
            model.actuator_gear[a, 0] *= back


class ResettableMujoco(gym.Wrapper):
    """A v5 MuJoCo env with the given dynamics; ``sim_state`` in every info; an episode also
    ends (``terminated``) once the robot tips past its ``max_pitch``."""

    def __init__(self, dyn: MujocoDynamics, include_x: bool = False, **kwargs: Any) -> None:
        env = gym.make(ENV_IDS[dyn.scenario],
                       exclude_current_positions_from_observation=not include_x, **kwargs)
        super().__init__(env)
        self.dynamics = dyn
        apply_dynamics(self.unwrapped.model, dyn)

    @property
    def sim_state(self) -> np.ndarray:
        data = self.unwrapped.data
        return np.concatenate([data.qpos, data.qvel]).astype(np.float64)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = self.env.reset(seed=seed)
        if options and options.get("state") is not None:
            raw = self.unwrapped
            state = np.asarray(options["state"], dtype=np.float64)
            nq, nv = raw.model.nq, raw.model.nv
            if state.shape != (nq + nv,):
                raise ValueError(f"sim_state must have {nq + nv} values (qpos ‖ qvel), "
                                 f"got {state.shape}")
            raw.set_state(state[:nq], state[nq:])
            obs = raw._get_obs()
        info["sim_state"] = self.sim_state
        return obs, info

    def step(self, action: np.ndarray):
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["sim_state"] = self.sim_state
        tipped = bool(self.dynamics.tipped(self.unwrapped.data.qpos[2]))
        return obs, reward, terminated or tipped, truncated, info


def make_mujoco_env(scenario: str, dynamics: dict, include_x: bool = False,
                    **kwargs: Any) -> ResettableMujoco:
    """Factory: e.g. ``make_mujoco_env("hopper", {"gravity": 12.0})``."""
    return ResettableMujoco(MujocoDynamics.from_dict(scenario, dynamics), include_x, **kwargs)
