"""Environments: the paper's Driving task and the Panda push (single and vectorised),
registered with gymnasium; the MuJoCo tasks are gymnasium's own v5 envs with changed models."""

import gymnasium as gym

from oodil.envs.driving import DrivingEnv, DrivingVectorEnv, render_map
from oodil.envs.driving_world import DrivingDynamics

DRIVING_ID = "oodil/Driving-v0"
PANDA_ID = "oodil/PandaPush-v0"  # PyBullet loads only when the env is made

if DRIVING_ID not in gym.registry:
    gym.register(
        id=DRIVING_ID,
        entry_point="oodil.envs.driving:DrivingEnv",
        vector_entry_point="oodil.envs.driving:DrivingVectorEnv",
    )


if PANDA_ID not in gym.registry:
    gym.register(
        id=PANDA_ID,
        entry_point="oodil.envs.panda:PandaPushEnv",
        vector_entry_point="oodil.envs.panda:PandaVectorEnv",
    )

__all__ = ["DRIVING_ID", "PANDA_ID", "DrivingDynamics", "DrivingEnv", "DrivingVectorEnv",
           "render_map"]
