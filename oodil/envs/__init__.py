"""Environments: the paper's Driving task (single and vectorised), registered with gymnasium."""

import gymnasium as gym

from oodil.envs.driving import DrivingEnv, DrivingVectorEnv, render_map
from oodil.envs.driving_world import DrivingDynamics

DRIVING_ID = "oodil/Driving-v0"

if DRIVING_ID not in gym.registry:
    gym.register(
        id=DRIVING_ID,
        entry_point="oodil.envs.driving:DrivingEnv",
        vector_entry_point="oodil.envs.driving:DrivingVectorEnv",
    )

__all__ = ["DRIVING_ID", "DrivingDynamics", "DrivingEnv", "DrivingVectorEnv", "render_map"]
