"""Weighted state-only GAIL: SB3 PPO as the policy optimiser, our discriminator as the reward.

Written here (rather than taken from the `imitation` library) because the method needs two
things that library does not offer: a state-only discriminator D(s, s') with the paper's labels
(read out afterwards as transferability), and demonstration batches drawn with per-transition
weights (Eq. 7). Everything else is stock stable-baselines3 PPO on a vectorised environment.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import torch
from gymnasium.vector import VectorEnv
from stable_baselines3 import PPO
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.utils import FloatSchedule
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from oodil.adversarial.adversary import (
    AdversarialResult,
    AdversarialReward,
    DemoBatches,
    DiscriminatorTrainer,
    Evaluator,
    ImitationCallback,
    adversary_for,
    learn_and_keep,
    policy_batch,
)
from oodil.adversarial.discriminator import TransitionDiscriminator
from oodil.adversarial.selection import Checkpoints
from oodil.adversarial.vec_env import ImitationVecEnv
from oodil.config.settings import GAILConfig
from oodil.data.standardise import counted_by, mean_and_std
from oodil.runtime.model_files import register_policy_class
from oodil.runtime.progress import silence_sb3

EnvFactory = Callable[[int], VectorEnv]


@register_policy_class
class StandardisedInput(BaseFeaturesExtractor):
    """The policy's input layer: (s - mean) / std with fixed statistics of the demonstrations.

    MuJoCo states mix positions and velocities of very different scales. Fixed statistics
    (rather than a running ``VecNormalize``) live inside the saved policy, so every consumer of
    the zip (evaluation, fine-tuning) feeds it raw states and gets the same actions.
    """

    def __init__(self, observation_space, mean: list[float], std: list[float]) -> None:
        super().__init__(observation_space, int(np.prod(observation_space.shape)))
        self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32))
        self.register_buffer("std", torch.as_tensor(std, dtype=torch.float32))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return (obs.flatten(1) - self.mean) / self.std


def standardised_input(mean: np.ndarray | list[float], std: np.ndarray | list[float]) -> dict:
    """SB3 policy kwargs whose input layer is ``StandardisedInput`` with these statistics."""
    return {"features_extractor_class": StandardisedInput,
            "features_extractor_kwargs": {"mean": np.asarray(mean).tolist(),
                                          "std": np.asarray(std).tolist()}}


class _GAILCallback(ImitationCallback):
    """After every rollout: discriminator steps on that rollout against weighted demo batches
    (and the evaluations of ``ImitationCallback``)."""

    def __init__(self, venv: ImitationVecEnv, disc: TransitionDiscriminator,
                 trainer: DiscriminatorTrainer, cfg: GAILConfig,
                 evaluator: Evaluator | None, eval_every: int,
                 progress: Callable[[int, dict], None] | None, start: float,
                 checkpoints: Checkpoints | None = None) -> None:
        super().__init__(disc, evaluator, eval_every, progress, start, checkpoints)
        self.venv, self.cfg, self.trainer = venv, cfg, trainer

    def _on_rollout_end(self) -> None:
        s, s_next = self.venv.pop_transitions()
        if self.checkpoints is not None and self.checkpoints.due(int(self.num_timesteps)):
            self.checkpoints.record(int(self.num_timesteps), self.model.policy, s, s_next,
                                    self.disc)
        ends = self.venv.pop_terminal_states() if self.disc.absorbing else None
        self.last_loss = self.trainer.step(policy_batch(s, s_next, ends),
                                           self.cfg.disc_updates)
        self.report()


def make_ppo(cfg: GAILConfig, env: VecEnv, seed: int, policy_kwargs: dict | None = None
             ) -> PPO:
    """SB3 PPO with these settings: the one policy optimiser of GAIL, f-MDP and the
    throughput benchmark."""
    kwargs = {"net_arch": list(cfg.policy_hidden), "log_std_init": cfg.log_std_init,
              **(policy_kwargs or {})}
    model = PPO("MlpPolicy", env, n_steps=cfg.n_steps, batch_size=cfg.batch_size,
                n_epochs=cfg.n_epochs, gamma=cfg.gamma,
                learning_rate=(_linear(cfg.learning_rate) if cfg.anneal_lr
                               else cfg.learning_rate),
                gae_lambda=cfg.gae_lambda, clip_range=cfg.clip_range,
                ent_coef=cfg.ent_coef, seed=seed, verbose=0, device="cpu",
                policy_kwargs=kwargs)
    return silence_sb3(model)


def _linear(start: float) -> Callable[[float], float]:
    return lambda progress_remaining: start * progress_remaining


def train_gail(make_env: EnvFactory, demo_s: np.ndarray, demo_next: np.ndarray,
               weights: np.ndarray | None, cfg: GAILConfig, total_steps: int, seed: int,
               evaluator: Evaluator | None = None, eval_every: int = 0,
               progress: Callable[[int, dict], None] | None = None,
               init_policy: PPO | None = None,
               init_discriminator: TransitionDiscriminator | None = None,
               demo_terminal: np.ndarray | None = None,
               checkpoints: Checkpoints | None = None,
               disc_scaling: tuple[np.ndarray, np.ndarray] | None = None) -> AdversarialResult:
    """GAIL in ``make_env``'s environment imitating the weighted demonstration transitions.

    ``weights`` None means uniform (plain GAIL). The environment's reward never reaches PPO:
    ``ImitationVecEnv`` replaces it with the discriminator's. Fine-tuning passes the trained
    policy and discriminator: a fresh discriminator would reward noise and knock a converged
    policy off course before it learns anything. ``demo_terminal`` (one bool per transition:
    its s' ended a trajectory by termination, see ``Demonstrations.terminal_transitions``) is
    what ``terminal: absorbing`` learns the reward of ending from. With ``checkpoints`` the
    policy kept is the checkpoint they choose (``selection.py``), not the last one.
    ``disc_scaling`` (mean, std per state dimension) standardises a new discriminator's input;
    None: the statistics of ``demo_s`` and ``demo_next``. The copies ``make_env`` builds are
    closed when training ends, or fails: the model returned keeps no environment to step.
    """
    absorbing = cfg.terminal == "absorbing"
    start = time.perf_counter()
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    demo = DemoBatches(demo_s, demo_next, weights, demo_terminal, absorbing, rng)
    by_weight = counted_by(cfg.standardise_by, weights)
    disc = adversary_for(demo_s, demo_next, cfg.discriminator, "gail.terminal",
                         init_discriminator, disc_scaling, by_weight)
    reward = AdversarialReward(disc, cfg.discriminator, cfg.gamma)
    venv = ImitationVecEnv(make_env(cfg.n_envs), reward.transition,
                           bootstrap_terminal=cfg.terminal == "bootstrap",
                           terminal_reward_fn=reward.terminal if absorbing else None)
    venv.seed(seed)
    learner_env = (VecNormalize(venv, norm_obs=False, norm_reward=True, gamma=cfg.gamma)
                   if cfg.normalise_reward else venv)
    policy_kwargs = (standardised_input(*mean_and_std(np.asarray(demo_s, dtype=np.float32),
                                                      by_weight))
                     if cfg.normalise_obs else {})
    if init_policy is None:
        model = make_ppo(cfg, learner_env, seed, policy_kwargs)
    else:  # continue training at these settings' schedules (a loaded zip keeps none)
        model = init_policy
        model.set_env(learner_env)
        model.learning_rate = (_linear(cfg.learning_rate) if cfg.anneal_lr
                               else cfg.learning_rate)
        model._setup_lr_schedule()
        model.clip_range = FloatSchedule(cfg.clip_range)
        silence_sb3(model)
    trainer = DiscriminatorTrainer(disc, demo, cfg.discriminator, rng)
    callback = _GAILCallback(venv, disc, trainer, cfg, evaluator, eval_every, progress, start,
                             checkpoints)
    return learn_and_keep(model, callback, learner_env, total_steps, init_policy is None,
                          checkpoints, start)
