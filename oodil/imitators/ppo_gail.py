"""PPO-GAIL: state-only GAIL with SB3 PPO as the generator (``oodil.adversarial.gail``), at
the ``gail`` settings (the transfer runs: with ``transfer.gail`` on top)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from stable_baselines3 import PPO

from oodil.adversarial.adversary import AdversarialResult
from oodil.adversarial.gail import train_gail
from oodil.config.settings import GAILConfig, Settings
from oodil.imitators.base import Algorithm


@dataclass(frozen=True)
class PPOGAIL:
    cfg: GAILConfig
    name: str = "ppo_gail"

    @property
    def n_envs(self) -> int:
        return self.cfg.n_envs

    def train(self, make_env: Any, demo_s: Any, demo_next: Any, weights: Any,
              total_steps: int, seed: int, **options: Any) -> AdversarialResult:
        return train_gail(make_env, demo_s, demo_next, weights, self.cfg, total_steps, seed,
                          **options)


def build(settings: Settings, stage: str) -> PPOGAIL:
    return PPOGAIL(settings.transfer_gail if stage == "transfer" else settings.gail)


ALGORITHMS = (Algorithm("ppo_gail", build, PPO,
                        "state-only GAIL, SB3 PPO generator (on-policy; the gail block)"),)
