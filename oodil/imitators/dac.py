"""DAC: off-policy state-only adversarial imitation with SB3 SAC as the generator
(``oodil.adversarial.dac``), at the ``dac`` settings (its generator and discriminator)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from stable_baselines3 import SAC

from oodil.adversarial.adversary import AdversarialResult
from oodil.adversarial.dac import train_dac
from oodil.config.settings import DACConfig, Settings
from oodil.imitators.base import Algorithm


@dataclass(frozen=True)
class DAC:
    cfg: DACConfig
    name: str = "dac"

    @property
    def n_envs(self) -> int:
        return self.cfg.generator.n_envs

    def train(self, make_env: Any, demo_s: Any, demo_next: Any, weights: Any,
              total_steps: int, seed: int, **options: Any) -> AdversarialResult:
        return train_dac(make_env, demo_s, demo_next, weights, self.cfg, total_steps, seed,
                         **options)


def build(settings: Settings, stage: str) -> DAC:
    """DAC at the ``dac`` settings; refused where the stage's steps end before SAC and the
    discriminator would take their first step."""
    steps = getattr(settings, stage).steps
    starts = settings.dac.generator.learning_starts
    if steps <= starts:
        raise ValueError(f"{stage}.steps ({steps}) must exceed dac.generator.learning_starts "
                         f"({starts}): nothing would be learned")
    return DAC(settings.dac)


ALGORITHMS = (Algorithm("dac", build, SAC,
                        "off-policy state-only adversarial imitation, SB3 SAC generator, "
                        "rewards relabelled from the current discriminator (the dac block)"),)
