"""Weighted state-only GAIL: SB3 PPO as the policy optimiser, our discriminator as the reward.

Written here (rather than taken from the `imitation` library) because the method needs two
things that library does not offer: a state-only discriminator D(s, s') with the paper's labels
(read out afterwards as transferability), and demonstration batches drawn with per-transition
weights (Eq. 7). Everything else is stock stable-baselines3 PPO on a vectorised environment.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from gymnasium.vector import VectorEnv
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.utils import FloatSchedule
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from oodil.adversarial.discriminator import (
    TransitionDiscriminator,
    discriminator_loss,
    gradient_penalty,
    save_discriminator,
)
from oodil.adversarial.sampler import WeightedTransitionSampler
from oodil.adversarial.selection import Checkpoints
from oodil.adversarial.vec_env import ImitationVecEnv
from oodil.config.settings import GAILConfig
from oodil.data.standardise import mean_and_std
from oodil.runtime.model_files import save_sb3
from oodil.runtime.progress import silence_sb3

EnvFactory = Callable[[int], VectorEnv]
Evaluator = Callable[[PPO, "TransitionDiscriminator"], dict]  # the policy and discriminator


@dataclass
class GAILResult:
    model: PPO
    discriminator: TransitionDiscriminator
    curve: list[dict] = field(default_factory=list)  # evaluations during training
    env_steps: int = 0
    seconds: float = 0.0
    selection: dict | None = None  # which checkpoint was kept and why (selection.py)


def save_gail(result: GAILResult, policy: Path, discriminator: Path, description: Path,
              facts: dict) -> None:
    """Save a trained GAIL: the policy (SB3 zip), its discriminator and a JSON description
    (``facts``, then its env steps; no timings). Every GAIL job ends this way."""
    policy.parent.mkdir(parents=True, exist_ok=True)
    save_sb3(result.model, policy)
    save_discriminator(str(discriminator), result.discriminator)
    extra = {"selection": result.selection} if result.selection else {}
    description.write_text(json.dumps({**facts, "env_steps": result.env_steps, **extra},
                                      indent=2) + "\n")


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


class _GAILCallback(BaseCallback):
    """After every rollout: discriminator steps on that rollout against weighted demo batches.
    Every ``eval_every`` steps: the evaluator (true reward, evaluation only) on a separate env;
    its row also holds ``seconds``, the training time so far without the evaluations."""

    def __init__(self, venv: ImitationVecEnv, disc: TransitionDiscriminator,
                 demo: tuple[torch.Tensor, ...],
                 sampler: WeightedTransitionSampler, cfg: GAILConfig, rng: np.random.Generator,
                 evaluator: Evaluator | None, eval_every: int,
                 progress: Callable[[int, dict], None] | None, start: float,
                 checkpoints: Checkpoints | None = None) -> None:
        super().__init__()
        self.checkpoints = checkpoints
        self.start, self.eval_seconds = start, 0.0
        self.venv, self.disc, self.cfg, self.rng = venv, disc, cfg, rng
        self.demo, self.sampler = demo, sampler  # (s, s') or (s, s', absorbed, next_absorbed)
        self.opt = torch.optim.Adam(disc.parameters(), lr=cfg.disc_lr)
        self.evaluator, self.eval_every, self.progress = evaluator, eval_every, progress
        self.curve: list[dict] = []
        self.next_eval = 0
        self.last_loss = float("nan")

    def _evaluate(self) -> None:
        if self.evaluator is not None:
            began = time.perf_counter()
            row = {"step": int(self.num_timesteps),
                   "seconds": round(began - self.start - self.eval_seconds, 3)}
            was_training = self.disc.training
            self.disc.eval()
            row.update(self.evaluator(self.model, self.disc))
            self.disc.train(was_training)
            self.curve.append(row)
            self.eval_seconds += time.perf_counter() - began

    def _on_training_start(self) -> None:
        if self.eval_every:
            self._evaluate()
            self.next_eval = self.eval_every

    def _on_step(self) -> bool:
        if self.eval_every and self.num_timesteps >= self.next_eval:
            self._evaluate()
            self.next_eval += self.eval_every
        return True

    def _on_rollout_end(self) -> None:
        s, s_next = self.venv.pop_transitions()
        if self.checkpoints is not None and self.checkpoints.due(int(self.num_timesteps)):
            self.checkpoints.record(int(self.num_timesteps), self.model.policy, s, s_next,
                                    self.disc)
        policy = (torch.from_numpy(s), torch.from_numpy(s_next))
        if self.disc.absorbing:
            policy = with_absorbing_ends(*policy, torch.from_numpy(self.venv.pop_terminal_states()))
        n = len(policy[0])
        batch = min(self.cfg.disc_batch, n)
        for _ in range(self.cfg.disc_updates):
            p_idx = torch.from_numpy(self.rng.integers(0, n, batch))
            d_idx = torch.from_numpy(self.sampler.sample(batch))
            demo_batch = tuple(t[d_idx] for t in self.demo)
            policy_batch = tuple(t[p_idx] for t in policy)
            bce = discriminator_loss(self.disc, demo_batch, policy_batch)
            loss = bce
            if self.cfg.disc_grad_penalty:
                alpha = torch.from_numpy(self.rng.random((batch, 1), dtype=np.float32))
                loss = bce + self.cfg.disc_grad_penalty * gradient_penalty(
                    self.disc, demo_batch, policy_batch, alpha)
            self.opt.zero_grad()
            loss.backward()
            self.opt.step()
        self.last_loss = bce.item()  # the cross-entropy alone, comparable with or without GP
        if self.progress is not None:
            info = {"disc_loss": self.last_loss}
            if self.curve:
                info.update({k: v for k, v in self.curve[-1].items()
                             if k not in ("step", "seconds") and np.isscalar(v)})
            self.progress(int(self.num_timesteps), info)


def with_absorbing_ends(s: torch.Tensor, s_next: torch.Tensor, ends: torch.Tensor
                        ) -> tuple[torch.Tensor, ...]:
    """(s, s', absorbed, next_absorbed) with two more transitions per terminal state s_T:
    (s_T, absorbing) and (absorbing, absorbing), as DAC adds them to its buffer.

    The absorbing side holds s_T, not DAC's one shared absorbing state: where every
    demonstration terminates (Panda's pushes all end at the goal) a shared one is simply
    "expert-like", and its discounted return made *any* end worth chasing (measured: the
    straight-push cluster's policy learned to knock the box off within 6 steps). Remembering
    s_T lets the discriminator pay for ending where the demonstrations end, and only there."""
    k, n = len(ends), len(s)
    flag = torch.zeros(n + 2 * k)
    absorbed, next_absorbed = flag.clone(), flag.clone()
    absorbed[n + k:] = 1
    next_absorbed[n:] = 1
    return (torch.cat([s, ends, ends]), torch.cat([s_next, ends, ends]), absorbed,
            next_absorbed)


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
               disc_scaling: tuple[np.ndarray, np.ndarray] | None = None) -> GAILResult:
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
    if absorbing and demo_terminal is None:
        raise ValueError("gail.terminal absorbing needs to know which demonstrations "
                         "terminated (demo_terminal)")
    start = time.perf_counter()
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    demo_s = np.ascontiguousarray(demo_s, dtype=np.float32)
    demo_next = np.ascontiguousarray(demo_next, dtype=np.float32)
    weights = np.ones(len(demo_s)) if weights is None else np.asarray(weights, dtype=np.float64)
    demo: tuple[torch.Tensor, ...] = (torch.from_numpy(demo_s), torch.from_numpy(demo_next))
    if absorbing:
        ends = np.flatnonzero(np.asarray(demo_terminal, dtype=bool))
        demo = with_absorbing_ends(*demo, torch.from_numpy(demo_next[ends]))
        weights = np.concatenate([weights, weights[ends], weights[ends]])
    sampler = WeightedTransitionSampler(weights, rng)
    if init_discriminator is None:
        mean, std = (mean_and_std(np.concatenate([demo_s, demo_next]))
                     if disc_scaling is None else disc_scaling)
        disc = TransitionDiscriminator(demo_s.shape[1], cfg.disc_hidden, mean, std,
                                       absorbing=absorbing)
    else:
        disc = init_discriminator
        if disc.absorbing != absorbing:
            raise ValueError(f"the discriminator to fine-tune was trained "
                             f"{'with' if disc.absorbing else 'without'} absorbing states; "
                             f"gail.terminal is {cfg.terminal!r}")
        disc.train()

    def reward_fn(s: np.ndarray, s_next: np.ndarray) -> np.ndarray:
        return np.clip(disc.reward(s, s_next, cfg.reward), -cfg.reward_clip, cfg.reward_clip)

    def terminal_reward_fn(s_end: np.ndarray) -> np.ndarray:
        """The discounted return of the absorbing state that follows s_T (DAC)."""
        n = len(s_end)
        ones = np.ones(n, np.float32)
        into = disc.reward(s_end, s_end, cfg.reward, np.zeros(n, np.float32), ones)
        stay = disc.reward(s_end, s_end, cfg.reward, ones, ones)
        clip = cfg.reward_clip
        return cfg.gamma * (np.clip(into, -clip, clip)
                            + cfg.gamma / (1 - cfg.gamma) * np.clip(stay, -clip, clip))

    venv = ImitationVecEnv(make_env(cfg.n_envs), reward_fn,
                           bootstrap_terminal=cfg.terminal == "bootstrap",
                           terminal_reward_fn=terminal_reward_fn if absorbing else None)
    venv.seed(seed)
    learner_env = (VecNormalize(venv, norm_obs=False, norm_reward=True, gamma=cfg.gamma)
                   if cfg.normalise_reward else venv)
    policy_kwargs: dict = {}
    if cfg.normalise_obs:
        mean, std = mean_and_std(demo_s)
        policy_kwargs.update(features_extractor_class=StandardisedInput,
                             features_extractor_kwargs={"mean": mean.tolist(),
                                                        "std": std.tolist()})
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
    callback = _GAILCallback(venv, disc, demo, sampler, cfg, rng, evaluator, eval_every,
                             progress, start, checkpoints)
    try:
        model.learn(total_timesteps=total_steps, callback=callback,
                    reset_num_timesteps=init_policy is None)
    finally:
        learner_env.close()
    if eval_every and (not callback.curve or callback.curve[-1]["step"] != model.num_timesteps):
        callback._evaluate()  # the end of training, unless the last rollout just evaluated it
    disc.eval()
    selection = None
    if checkpoints is not None:
        kept, scores = checkpoints.choose()
        model.policy.load_state_dict(checkpoints.states[kept])
        if checkpoints.keep_discriminator:
            disc.load_state_dict(checkpoints.discriminators[kept])
        selection = {"rule": checkpoints.rule, "kept_step": checkpoints.steps[kept],
                     "checkpoints": scores}
    return GAILResult(model=model, discriminator=disc, curve=callback.curve,
                      env_steps=int(model.num_timesteps), seconds=time.perf_counter() - start,
                      selection=selection)
