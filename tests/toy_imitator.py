"""An imitation algorithm written in one file, as a user would add one: ``still``, whose
policy is an untrained SB3 PPO (it learns nothing) and whose discriminator takes a few steps
on that policy's rollouts against the demonstrations drawn ∝ weight."""

from __future__ import annotations

from contextlib import closing
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO

from oodil.adversarial.adversary import (
    AdversarialResult,
    DemoBatches,
    DiscriminatorTrainer,
    adversary_for,
    policy_batch,
)
from oodil.adversarial.vec_env import ImitationVecEnv
from oodil.config.settings import DiscriminatorConfig
from oodil.imitators.base import Algorithm


@dataclass(frozen=True)
class Still:
    name: str = "still"
    n_envs: int = 2

    def train(self, make_env: Any, demo_s: np.ndarray, demo_next: np.ndarray,
              weights: np.ndarray | None, total_steps: int, seed: int,
              **options: Any) -> AdversarialResult:
        torch.manual_seed(seed)
        rng = np.random.default_rng(seed)
        cfg = DiscriminatorConfig(hidden=(8,), batch=32, terminal="end")
        disc = adversary_for(demo_s, demo_next, cfg, "still", options.get("init_discriminator"),
                             options.get("disc_scaling"))
        trainer = DiscriminatorTrainer(disc, DemoBatches(demo_s, demo_next, weights, None,
                                                         False, rng), cfg, rng)
        venv = ImitationVecEnv(make_env(self.n_envs))
        with closing(venv):
            model = PPO("MlpPolicy", venv, n_steps=8, batch_size=16, seed=seed, device="cpu")
            obs = venv.reset()
            for _ in range(max(1, total_steps // self.n_envs)):
                obs, *_ = venv.step(model.predict(obs, deterministic=True)[0])
            trainer.step(policy_batch(*venv.pop_transitions(), None), updates=3)
        disc.eval()
        return AdversarialResult(model=model, discriminator=disc, env_steps=total_steps)


ALGORITHM = Algorithm("still", lambda settings, stage: Still(), PPO, "a test's toy")
