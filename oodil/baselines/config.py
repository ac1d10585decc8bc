"""Settings of the feasibility baselines (``baselines`` in params.yaml)."""

from __future__ import annotations

from dataclasses import dataclass

from oodil.params import dataclass_from_section


@dataclass(frozen=True)
class BaselineConfig:
    gamma: float = 0.99  # discount of the tracking distance along a demonstration
    fail_distance: float = 3.0  # distance (std units) charged per step after an early end
    id_rollout_steps: int = 100_000  # imitator transitions that train g(s, s' - s) -> a
    id_calibration_steps: int = 50_000  # a separate rollout whose episodes calibrate scores
    id_calibration_episodes: int = 200  # at most this many of those episodes
    id_n_envs: int = 64
    id_hidden: tuple[int, ...] = (256, 256)
    id_epochs: int = 20
    id_batch_size: int = 256
    id_learning_rate: float = 1e-3
    fmdp_steps: int = 300_000  # PPO steps of the tracking policy, per demonstrator group

    def __post_init__(self) -> None:
        if not 0 < self.gamma <= 1:
            raise ValueError(f"baselines.gamma must be in (0, 1], got {self.gamma}")

    @classmethod
    def from_params(cls, p: dict) -> BaselineConfig:
        return dataclass_from_section(cls, "baselines", p)
