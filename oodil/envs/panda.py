"""Simulated Franka Panda pushing a box, with some arm joints disabled (paper §5.3, App. C.4).

PyBullet in direct mode (no GUI) with the Panda model bundled in ``pybullet_data``. The arm
stands at the origin of a table (the ground plane, z = 0); a 5 cm box starts at x = 0.5 and is
pushed along +x to the goal x = 0.81. A disabled joint is held at its home angle (or at the
angle given in ``held``, the other joints' home then found by IK) by a stiff position
controller and has no action dimension; every enabled joint takes a velocity target
(action in [-1, 1] times ``MAX_JOINT_SPEED``). Observation: end-effector xyz and box xyz.

Reward (the paper's): progress of the box towards the goal (metres × ``PROGRESS_SCALE``),
+1000 and the end of the episode when the box reaches the goal, -1000 and the end when the box
falls off the table or the end effector passes the box.

``sim_state`` = joint angles and velocities of the 7 arm joints, the box's position,
orientation (quaternion) and linear and angular velocity: ``reset(options={"state": ...})``
restores it exactly.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from oodil.envs.quiet import quiet_import, silenced_stdout
from oodil.envs.seeding import per_env_seeds

pybullet, pybullet_data, BulletClient = quiet_import()

ARM_JOINTS = 7  # the paper numbers them 1..7; PyBullet indices 0..6
FINGERS = (9, 10)
EE_LINK = 11  # panda_grasptarget: between the fingertips
# hand pointing down 3 cm above the table at x = 0.40, 7.5 cm behind the box's centre (IK)
HOME = np.array([0.0, 0.305, 0.0, -2.688, 0.0, 2.993, 0.785])
HOME_HAND = np.array([0.40, 0.0, 0.03])
START_NOISE = 0.03  # rad, std of the Gaussian noise on every enabled joint's home angle at reset
MAX_JOINT_SPEED = 1.0  # rad/s at |action| = 1
SIM_DT = 1.0 / 240.0
FRAME_SKIP = 8  # simulation steps per action: 30 Hz control
BOX_HALF = 0.025
BOX_START = np.array([0.5, 0.0, BOX_HALF])
GOAL_X = 0.81
TABLE_END_X = 0.95  # the table's far edge: a box beyond it falls
FALL_Z = -0.05
PASS_MARGIN = 0.03  # the end effector "passes" the box beyond box x + this
PROGRESS_SCALE = 100.0
MAX_EPISODE_STEPS = 200
SIM_STATE_DIM = 2 * ARM_JOINTS + 13  # joints (q, qdot), box (pos 3, quat 4, lin 3, ang 3)
OBS_DIM = 6


DAMPING = 1e-3  # of the damped least squares below


def damped_least_squares(jac: np.ndarray, v: np.ndarray, damping: float = DAMPING) -> np.ndarray:
    """Joint velocities that move the hand at ``v`` (m/s) through the (3, n) Jacobian ``jac``."""
    return jac.T @ np.linalg.solve(jac @ jac.T + damping * np.eye(3), v)


def enabled_joints(disabled: tuple[int, ...]) -> list[int]:
    """PyBullet indices of the enabled arm joints, for disabled joints numbered 1..7."""
    bad = [j for j in disabled if not 1 <= int(j) <= ARM_JOINTS]
    if bad:
        raise ValueError(f"disabled joints are numbered 1..{ARM_JOINTS}, got {bad}")
    return [j for j in range(ARM_JOINTS) if j + 1 not in set(int(x) for x in disabled)]


class PandaPushEnv(gym.Env):
    """One arm and one box; ``disabled`` lists the paper's joint numbers (1..7) held fixed, at
    their HOME angles or at the angles in ``held`` (joint number -> radians)."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, disabled: tuple[int, ...] = (1, 3),
                 max_episode_steps: int = MAX_EPISODE_STEPS,
                 render_mode: str | None = None,
                 held: dict[int, float] | None = None) -> None:
        self.disabled = tuple(sorted(int(j) for j in disabled))
        self.enabled = enabled_joints(self.disabled)
        self.held = {int(j): float(a) for j, a in (held or {}).items()}
        if not set(self.held) <= set(self.disabled):
            raise ValueError(f"held angles are for disabled joints only: held "
                             f"{sorted(self.held)}, disabled {list(self.disabled)}")
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.action_space = gym.spaces.Box(-1.0, 1.0, (len(self.enabled),), np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
        with silenced_stdout():
            self.sim = BulletClient(connection_mode=pybullet.DIRECT)
        self.sim.setAdditionalSearchPath(pybullet_data.getDataPath())
        self.sim.setGravity(0, 0, -9.81)
        self.sim.setTimeStep(SIM_DT)
        self.sim.loadURDF("plane.urdf")
        self.arm = self.sim.loadURDF("franka_panda/panda.urdf", useFixedBase=True)
        shape = self.sim.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[BOX_HALF] * 3)
        visual = self.sim.createVisualShape(pybullet.GEOM_BOX, halfExtents=[BOX_HALF] * 3,
                                            rgbaColor=[0.85, 0.3, 0.2, 1])
        self.box = self.sim.createMultiBody(0.2, shape, visual, BOX_START.tolist())
        self.sim.changeDynamics(self.box, -1, lateralFriction=0.6, spinningFriction=0.01)
        goal = self.sim.createVisualShape(pybullet.GEOM_BOX, halfExtents=[0.004, 0.3, 0.0005],
                                          rgbaColor=[0.1, 0.6, 0.2, 1])  # seen, not felt
        self.sim.createMultiBody(0, -1, goal, [GOAL_X + BOX_HALF, 0.0, 0.0005])
        for link in (6, 7, 8, *FINGERS):  # a slippery hand: the box does not pivot on the
            self.sim.changeDynamics(self.arm, link, lateralFriction=0.05)  # finger tip
        self.fixed = [j for j in range(ARM_JOINTS) if j not in self.enabled]  # 0-based
        self._movable = [i for i in range(self.sim.getNumJoints(self.arm))
                         if self.sim.getJointInfo(self.arm, i)[2] != pybullet.JOINT_FIXED]
        self._steps = 0
        self._box_x = BOX_START[0]
        self.home = self._home_pose()

    def _home_pose(self) -> np.ndarray:
        """HOME, or, when a disabled joint is held at another angle, the pose the enabled joints
        reach (``reach``) with the hand at HOME_HAND."""
        q = HOME.copy()
        if not self.held:
            return q
        for j, angle in self.held.items():
            q[j - 1] = angle
        return self.reach(q, HOME_HAND, iterations=300)

    def reach(self, q: np.ndarray, target: np.ndarray, iterations: int) -> np.ndarray:
        """Kinematics only (no contacts, no time): from joint angles ``q``, the enabled joints'
        angles after ``iterations`` damped-least-squares steps (at most 0.1 rad each, joint
        limits kept 0.01 rad inside) towards the hand at ``target``. Leaves the arm posed there."""
        info = [self.sim.getJointInfo(self.arm, j) for j in range(ARM_JOINTS)]
        lo, hi = (np.array([i[k] for i in info]) for k in (8, 9))
        q = np.array(q, dtype=np.float64)
        for _ in range(iterations):
            self._pose(q)
            dq = damped_least_squares(self.ee_jacobian(), np.asarray(target) - self.ee_position())
            q[self.enabled] = np.clip(q[self.enabled] + np.clip(dq, -0.1, 0.1),
                                      lo[self.enabled] + 0.01, hi[self.enabled] - 0.01)
        self._pose(q)
        return q

    def _pose(self, q: np.ndarray) -> None:
        for j in range(ARM_JOINTS):
            self.sim.resetJointState(self.arm, j, q[j], 0.0)

    # -- state -------------------------------------------------------------------------------
    @property
    def sim_state(self) -> np.ndarray:
        joints = self.sim.getJointStates(self.arm, range(ARM_JOINTS))
        q, qd = [js[0] for js in joints], [js[1] for js in joints]
        pos, orn = self.sim.getBasePositionAndOrientation(self.box)
        lin, ang = self.sim.getBaseVelocity(self.box)
        return np.array([*q, *qd, *pos, *orn, *lin, *ang], dtype=np.float64)

    def set_sim_state(self, state: np.ndarray) -> None:
        state = np.asarray(state, dtype=np.float64)
        if state.shape != (SIM_STATE_DIM,):
            raise ValueError(f"a Panda sim_state has {SIM_STATE_DIM} values, got {state.shape}")
        q, qd = state[:ARM_JOINTS], state[ARM_JOINTS:2 * ARM_JOINTS]
        for j in range(ARM_JOINTS):
            self.sim.resetJointState(self.arm, j, q[j], qd[j])
        for f in FINGERS:
            self.sim.resetJointState(self.arm, f, 0.0, 0.0)
        b = state[2 * ARM_JOINTS:]
        self.sim.resetBasePositionAndOrientation(self.box, b[:3].tolist(), b[3:7].tolist())
        self.sim.resetBaseVelocity(self.box, b[7:10].tolist(), b[10:13].tolist())
        self._hold = q.copy()
        self._box_x = float(b[0])

    def ee_position(self) -> np.ndarray:
        return np.array(self.sim.getLinkState(self.arm, EE_LINK, computeForwardKinematics=True)[4])

    def box_position(self) -> np.ndarray:
        return np.array(self.sim.getBasePositionAndOrientation(self.box)[0])

    def _obs(self) -> np.ndarray:
        return np.concatenate([self.ee_position(), self.box_position()]).astype(np.float32)

    def ee_jacobian(self) -> np.ndarray:
        """(3, n_enabled) linear Jacobian of the end effector in the enabled joints."""
        q = [s[0] for s in self.sim.getJointStates(self.arm, self._movable)]
        lin, _ = self.sim.calculateJacobian(self.arm, EE_LINK, [0.0, 0.0, 0.0], q,
                                            [0.0] * len(q), [0.0] * len(q))
        return np.asarray(lin)[:, self.enabled]

    # -- gymnasium -----------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        state = (options or {}).get("state")
        if state is None:
            q = self.home.copy()
            q[self.enabled] += START_NOISE * self.np_random.standard_normal(len(self.enabled))
            state = np.concatenate([q, np.zeros(ARM_JOINTS), BOX_START, [0, 0, 0, 1],
                                    np.zeros(6)])
        self.set_sim_state(state)
        self._steps = 0
        return self._obs(), {"sim_state": self.sim_state}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(len(self.enabled)), -1, 1)
        self.sim.setJointMotorControlArray(self.arm, self.enabled, pybullet.VELOCITY_CONTROL,
                                           targetVelocities=(a * MAX_JOINT_SPEED).tolist(),
                                           forces=[87.0] * len(self.enabled))
        if self.fixed:
            self.sim.setJointMotorControlArray(self.arm, self.fixed, pybullet.POSITION_CONTROL,
                                               targetPositions=self._hold[self.fixed].tolist(),
                                               targetVelocities=[0.0] * len(self.fixed),
                                               forces=[1e4] * len(self.fixed),
                                               positionGains=[1.0] * len(self.fixed))
        self.sim.setJointMotorControlArray(self.arm, list(FINGERS), pybullet.POSITION_CONTROL,
                                           targetPositions=[0.0, 0.0], forces=[20.0, 20.0])
        for _ in range(FRAME_SKIP):
            self.sim.stepSimulation()
        for j in self.fixed:  # a disabled joint does not move, whatever the contacts do
            self.sim.resetJointState(self.arm, j, self._hold[j], 0.0)
        self._steps += 1
        obs = self._obs()
        reward, terminated, success = self._outcome(obs)
        truncated = self._steps >= self.max_episode_steps and not terminated
        return obs, reward, terminated, truncated, {"sim_state": self.sim_state,
                                                    "success": success}

    def _outcome(self, obs: np.ndarray) -> tuple[float, bool, bool]:
        ee, box = obs[:3], obs[3:]
        reward = PROGRESS_SCALE * (float(box[0]) - self._box_x)
        self._box_x = float(box[0])
        if box[0] >= GOAL_X:
            return reward + 1000.0, True, True
        if box[2] < FALL_Z or box[0] > TABLE_END_X or ee[0] > box[0] + PASS_MARGIN:
            return reward - 1000.0, True, False
        return reward, False, False

    def render(self) -> np.ndarray:
        view = self.sim.computeViewMatrix([0.9, -1.3, 0.75], [0.4, 0.0, 0.2], [0, 0, 1])
        proj = self.sim.computeProjectionMatrixFOV(45, 4 / 3, 0.05, 5.0)
        _, _, rgb, _, _ = self.sim.getCameraImage(
            400, 300, view, proj, renderer=pybullet.ER_TINY_RENDERER)
        return np.asarray(rgb, dtype=np.uint8).reshape(300, 400, 4)[:, :, :3]

    def close(self) -> None:
        if getattr(self, "sim", None) is not None:
            self.sim.disconnect()
            self.sim = None


class PandaVectorEnv(VectorEnv):
    """N Panda envs of one arm stepped in a loop, with same-step autoreset (as
    ``MujocoVectorEnv``): env i reset with ``seed + i`` behaves as ``PandaPushEnv`` reset with
    that seed. ``info["success"]`` flags the envs whose episode just reached the goal."""

    metadata: ClassVar[dict] = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, num_envs: int, disabled: tuple[int, ...] = (1, 3),
                 max_episode_steps: int = MAX_EPISODE_STEPS,
                 with_sim_state: bool = False) -> None:
        self.num_envs = int(num_envs)
        self.with_sim_state = with_sim_state
        self.envs = [PandaPushEnv(disabled, max_episode_steps) for _ in range(self.num_envs)]
        self.single_observation_space = self.envs[0].observation_space
        self.single_action_space = self.envs[0].action_space
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space,
                                                              self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self._obs = np.zeros((self.num_envs, OBS_DIM), np.float32)

    def sim_states(self) -> np.ndarray:
        return np.stack([e.sim_state for e in self.envs])

    def reset_to(self, indices: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Put envs ``indices`` at stored sim_states (a new episode each); their observations."""
        idx = np.asarray(indices, dtype=np.int64)
        states = np.asarray(states, dtype=np.float64).reshape(len(idx), -1)
        for j, i in enumerate(idx):
            self._obs[i] = self.envs[i].reset(options={"state": states[j]})[0]
        return self._obs[idx].copy()

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        for i, (env, s) in enumerate(zip(self.envs, per_env_seeds(seed, self.num_envs),
                                         strict=True)):
            self._obs[i] = env.reset(seed=s)[0]
        info = {"sim_state": self.sim_states()} if self.with_sim_state else {}
        return self._obs.copy(), info

    def step(self, actions: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        actions = np.asarray(actions).reshape(self.num_envs, -1)
        reward = np.zeros(self.num_envs)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        success = np.zeros(self.num_envs, dtype=bool)
        for i, env in enumerate(self.envs):
            self._obs[i], reward[i], terminated[i], truncated[i], info = env.step(actions[i])
            success[i] = info["success"]
        infos: dict[str, Any] = {"success": success}
        if self.with_sim_state:
            infos["sim_state"] = self.sim_states()
        done = terminated | truncated
        if done.any():
            infos["final_obs"] = self._obs.copy()
            infos["_final_obs"] = done.copy()
            for i in np.flatnonzero(done):
                self._obs[i] = self.envs[i].reset()[0]
        return self._obs.copy(), reward, terminated, truncated, infos

    def close(self, **kwargs: Any) -> None:
        for env in self.envs:
            env.close()
