"""Off-policy state-only adversarial imitation (after DAC, Kostrikov et al., ICLR 2019, with
the state-only discriminator D(s, s') of GAIfO / OPOLO): SB3 SAC as the generator.

What makes it DAC rather than GAIL with another optimiser:

- **no stale reward**: the rewards the replay buffer stores are never read; each batch SAC
  draws is rewarded by the discriminator as it is at that moment (``RelabelledReplayBuffer``);
- **true terminations**: a terminated transition is not bootstrapped (SB3's ``dones``; a
  time limit is), and under ``terminal: absorbing`` its reward gains the discounted return of
  the absorbing state after it (``AdversarialReward.terminal``), learned from where the
  demonstrations end: no survival bonus, no free ending;
- **the discriminator** takes ``updates`` steps after every vector step once learning has
  started, on policy transitions drawn uniformly from the whole replay buffer against
  demonstrations drawn ∝ weight, with a gradient penalty.

SB3 (torch) is the generator rather than sbx-rl (JAX); why, with the measurements:
docs/experiments/imitators.md.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import torch
from stable_baselines3 import SAC
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from oodil.adversarial.adversary import (
    AdversarialResult,
    AdversarialReward,
    DemoBatches,
    DiscriminatorTrainer,
    Evaluator,
    ImitationCallback,
    Progress,
    adversary_for,
    learn_and_keep,
    policy_batch,
)
from oodil.adversarial.discriminator import TransitionDiscriminator
from oodil.adversarial.gail import EnvFactory, standardised_input
from oodil.adversarial.selection import SAMPLE, Checkpoints
from oodil.adversarial.vec_env import ImitationVecEnv
from oodil.config.settings import DACConfig, SACConfig
from oodil.data.standardise import counted_by, mean_and_std
from oodil.runtime.progress import silence_sb3

Relabel = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]  # s, s', terminated


class RelabelledReplayBuffer(ReplayBuffer):
    """SB3's replay buffer whose batches carry rewards computed when they are drawn:
    ``relabel(s, s', terminated)`` (set before learning); the stored rewards are never read."""

    relabel: Relabel | None = None

    def _get_samples(self, batch_inds: np.ndarray, env: VecNormalize | None = None
                     ) -> ReplayBufferSamples:
        if self.relabel is None:
            raise RuntimeError("RelabelledReplayBuffer: no relabel function; a batch would "
                               "carry the stored rewards")
        samples = super()._get_samples(batch_inds, env)
        terminated = samples.dones.numpy()[:, 0] > 0.5  # time limits are not dones here
        reward = self.relabel(samples.observations.numpy(),
                              samples.next_observations.numpy(), terminated)
        return samples._replace(rewards=torch.as_tensor(
            np.asarray(reward, dtype=np.float32).reshape(-1, 1)))

    def rows(self) -> int:
        """Vector steps stored."""
        return self.buffer_size if self.full else self.pos

    def transitions(self, step: np.ndarray, env: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, s', terminated) of the given (vector step, env) cells."""
        terminated = self.dones[step, env] * (1 - self.timeouts[step, env]) > 0.5
        return self.observations[step, env], self.next_observations[step, env], terminated

    def draw(self, n: int, rng: np.random.Generator
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``n`` stored transitions drawn uniformly with ``rng``."""
        return self.transitions(rng.integers(0, self.rows(), n),
                                rng.integers(0, self.n_envs, n))

    def latest(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(s, s') of up to the ``n`` most recent transitions (every env)."""
        steps = max(1, min(self.rows(), -(-n // self.n_envs)))
        idx = (self.pos - 1 - np.arange(steps)) % self.buffer_size
        s, s_next, _ = self.transitions(np.repeat(idx, self.n_envs),
                                        np.tile(np.arange(self.n_envs), steps))
        return s, s_next


def relabelling(reward: AdversarialReward, absorbing: bool) -> Relabel:
    """The reward of a replay batch: the discriminator's per transition and, with absorbing
    states, the absorbing state's discounted return added where the episode terminated (a
    time limit is no termination: the buffer bootstraps it)."""
    def relabel(s: np.ndarray, s_next: np.ndarray, terminated: np.ndarray) -> np.ndarray:
        r = reward.transition(s, s_next)
        if absorbing and terminated.any():
            r[terminated] += reward.terminal(s_next[terminated])
        return r

    return relabel


class _DACCallback(ImitationCallback):
    """After every vector step, once learning has started: ``updates`` discriminator steps
    on a replay batch; checkpoints of the policy with the latest transitions."""

    def __init__(self, buffer: RelabelledReplayBuffer, trainer: DiscriminatorTrainer,
                 disc: TransitionDiscriminator, updates: int, batch: int, learning_starts: int,
                 rng: np.random.Generator, evaluator: Evaluator | None, eval_every: int,
                 progress: Progress | None, start: float,
                 checkpoints: Checkpoints | None) -> None:
        super().__init__(disc, evaluator, eval_every, progress, start, checkpoints)
        self.buffer, self.trainer, self.updates, self.batch = buffer, trainer, updates, batch
        self.learning_starts, self.rng = learning_starts, rng

    def _on_step(self) -> bool:
        super()._on_step()
        step = int(self.num_timesteps)
        if self.buffer.rows() == 0 or step < self.learning_starts:
            return True
        s, s_next, terminated = self.buffer.draw(self.batch, self.rng)
        ends = s_next[terminated] if self.disc.absorbing else None
        self.last_loss = self.trainer.step(policy_batch(s, s_next, ends), self.updates)
        if self.checkpoints is not None and self.checkpoints.due(step):
            self.checkpoints.record(step, self.model.policy, *self.buffer.latest(SAMPLE),
                                    self.disc)
        self.report()
        return True


def entropy_coefficient(value: str) -> str | float:
    """``auto`` / ``auto_<init>`` as SAC takes them, anything else as a number."""
    if value == "auto" or value.startswith("auto_"):
        return value
    try:
        return float(value)
    except ValueError:
        raise ValueError(f"dac.generator.ent_coef must be auto, auto_<init> or a number, "
                         f"got {value!r}") from None


def make_sac(cfg: SACConfig, env: ImitationVecEnv, seed: int, policy_kwargs: dict) -> SAC:
    """SB3 SAC with these settings, its replay buffer relabelled (``relabel`` to be set)."""
    model = SAC("MlpPolicy", env, learning_rate=cfg.learning_rate, buffer_size=cfg.buffer_size,
                learning_starts=cfg.learning_starts, batch_size=cfg.batch_size, tau=cfg.tau,
                gamma=cfg.gamma, train_freq=1, gradient_steps=cfg.gradient_steps,
                ent_coef=entropy_coefficient(cfg.ent_coef),
                replay_buffer_class=RelabelledReplayBuffer,
                policy_kwargs={"net_arch": list(cfg.policy_hidden), **policy_kwargs},
                seed=seed, verbose=0, device="cpu")
    return silence_sb3(model)


def continue_sac(model: SAC, cfg: SACConfig, env: ImitationVecEnv) -> SAC:
    """A loaded SAC (which keeps no buffer and no schedule) set to train on ``env`` at these
    settings, with a new relabelled buffer filled by its own policy from the first step."""
    model.set_env(env)
    model.learning_rate = cfg.learning_rate
    model._setup_lr_schedule()
    model.gradient_steps, model.batch_size = cfg.gradient_steps, cfg.batch_size
    model.replay_buffer_class = RelabelledReplayBuffer
    model.replay_buffer = RelabelledReplayBuffer(
        cfg.buffer_size, env.observation_space, env.action_space, device="cpu",
        n_envs=env.num_envs, handle_timeout_termination=True)
    model.learning_starts = model.num_timesteps + cfg.batch_size
    return silence_sb3(model)


def train_dac(make_env: EnvFactory, demo_s: np.ndarray, demo_next: np.ndarray,
              weights: np.ndarray | None, cfg: DACConfig, total_steps: int, seed: int,
              evaluator: Evaluator | None = None, eval_every: int = 0,
              progress: Progress | None = None, init_policy: SAC | None = None,
              init_discriminator: TransitionDiscriminator | None = None,
              demo_terminal: np.ndarray | None = None,
              checkpoints: Checkpoints | None = None,
              disc_scaling: tuple[np.ndarray, np.ndarray] | None = None) -> AdversarialResult:
    """DAC in ``make_env``'s environment imitating the weighted demonstration transitions;
    the same arguments as ``train_gail`` (``weights`` None: uniform). The environment's reward
    never reaches SAC. The copies ``make_env`` builds are closed when training ends, or fails.
    """
    gen, dis = cfg.generator, cfg.discriminator
    absorbing = dis.terminal == "absorbing"
    start = time.perf_counter()
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    demo = DemoBatches(demo_s, demo_next, weights, demo_terminal, absorbing, rng)
    by_weight = counted_by(dis.standardise_by, weights)
    disc = adversary_for(demo_s, demo_next, dis, "dac.discriminator.terminal",
                         init_discriminator, disc_scaling, by_weight)
    relabel = relabelling(AdversarialReward(disc, dis, gen.gamma), absorbing)
    venv = ImitationVecEnv(make_env(gen.n_envs), None,
                           bootstrap_terminal=dis.terminal == "bootstrap", record=False)
    venv.seed(seed)
    policy_kwargs = (standardised_input(*mean_and_std(np.asarray(demo_s, dtype=np.float32),
                                                      by_weight))
                     if gen.normalise_obs else {})
    model = (make_sac(gen, venv, seed, policy_kwargs) if init_policy is None
             else continue_sac(init_policy, gen, venv))
    buffer = model.replay_buffer
    assert isinstance(buffer, RelabelledReplayBuffer)
    buffer.relabel = relabel
    trainer = DiscriminatorTrainer(disc, demo, dis, rng)
    callback = _DACCallback(buffer, trainer, disc, dis.updates, dis.batch,
                            model.learning_starts, rng, evaluator, eval_every, progress, start,
                            checkpoints)
    result = learn_and_keep(model, callback, venv, total_steps, init_policy is None,
                            checkpoints, start)
    model.replay_buffer = None  # the saved policy keeps no transitions
    return result
