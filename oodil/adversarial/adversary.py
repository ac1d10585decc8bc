"""What every adversarial imitator shares, whatever its generator: the demonstrations as the
discriminator draws them (∝ weight, with their absorbing ends), the discriminator's training
step, and the policy's reward read from the discriminator.

PPO-GAIL (``oodil.adversarial.gail``) steps the discriminator after each rollout and rewards
each transition as it is collected; DAC (``oodil.adversarial.dac``) steps it after each vector
step and rewards each transition when a batch is drawn from its replay buffer. Both use these
three pieces, so a weight, an absorbing end or a gradient penalty means the same in either.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback

from oodil.adversarial.discriminator import (
    TransitionDiscriminator,
    discriminator_loss,
    gradient_penalty,
    save_discriminator,
)
from oodil.adversarial.sampler import WeightedTransitionSampler
from oodil.adversarial.selection import Checkpoints
from oodil.config.settings import DiscriminatorConfig
from oodil.data.standardise import mean_and_std
from oodil.runtime.model_files import save_sb3

Batch = tuple[torch.Tensor, ...]  # (s, s') or (s, s', absorbed, next_absorbed)
Evaluator = Callable[[Any, TransitionDiscriminator], dict]  # the policy and discriminator
Progress = Callable[[int, dict], None]


@dataclass
class AdversarialResult:
    """A trained adversarial imitator: its policy (an SB3 model), its discriminator and its
    learning curve."""

    model: BaseAlgorithm
    discriminator: TransitionDiscriminator
    curve: list[dict] = field(default_factory=list)  # evaluations during training
    env_steps: int = 0
    seconds: float = 0.0
    selection: dict | None = None  # which checkpoint was kept and why (selection.py)


def save_adversarial(result: AdversarialResult, policy: Path, discriminator: Path,
                     description: Path, facts: dict) -> None:
    """The policy (SB3 zip), its discriminator and a JSON description (``facts``, then its
    env steps; no timings). Every imitation job ends this way."""
    policy.parent.mkdir(parents=True, exist_ok=True)
    save_sb3(result.model, policy)
    save_discriminator(str(discriminator), result.discriminator)
    extra = {"selection": result.selection} if result.selection else {}
    description.write_text(json.dumps({**facts, "env_steps": result.env_steps, **extra},
                                      indent=2) + "\n")


def with_absorbing_ends(s: torch.Tensor, s_next: torch.Tensor, ends: torch.Tensor) -> Batch:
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


def adversary_for(demo_s: np.ndarray, demo_next: np.ndarray, cfg: DiscriminatorConfig,
                  where: str, init: TransitionDiscriminator | None = None,
                  scaling: tuple[np.ndarray, np.ndarray] | None = None,
                  weights: np.ndarray | None = None) -> TransitionDiscriminator:
    """A new discriminator whose input is standardised by ``scaling`` (mean, std; None: the
    statistics of the demonstrations' s and s', as drawn ∝ ``weights`` where given), or
    ``init`` to train on, which must agree with ``cfg.terminal`` (the setting ``where``
    names) on absorbing states."""
    absorbing = cfg.terminal == "absorbing"
    if init is None:
        both = np.concatenate([demo_s, demo_next]).astype(np.float32)
        both_w = None if weights is None else np.concatenate([weights, weights])
        mean, std = mean_and_std(both, both_w) if scaling is None else scaling
        return TransitionDiscriminator(np.shape(demo_s)[1], cfg.hidden, mean, std,
                                       absorbing=absorbing)
    if init.absorbing != absorbing:
        raise ValueError(f"the discriminator to fine-tune was trained "
                         f"{'with' if init.absorbing else 'without'} absorbing states; "
                         f"{where} is {cfg.terminal!r}")
    init.train()
    return init


def keep_chosen(checkpoints: Checkpoints | None, policy: torch.nn.Module,
                disc: TransitionDiscriminator) -> dict | None:
    """Load the checkpoint ``checkpoints`` choose into the policy (and, where they keep
    them, its discriminator); the record of the choice, or None without checkpoints."""
    if checkpoints is None:
        return None
    kept, scores = checkpoints.choose()
    policy.load_state_dict(checkpoints.states[kept])
    if checkpoints.keep_discriminator:
        disc.load_state_dict(checkpoints.discriminators[kept])
    probes = {"probe_env_steps": checkpoints.probe_steps} if checkpoints.probe else {}
    return {"rule": checkpoints.rule, "kept_step": checkpoints.steps[kept],
            "checkpoints": scores, **probes}


def learn_and_keep(model: BaseAlgorithm, callback: ImitationCallback, env: Any,
                   total_steps: int, fresh: bool, checkpoints: Checkpoints | None,
                   start: float) -> AdversarialResult:
    """Train ``model`` for ``total_steps`` (counted from 0 when ``fresh``, else on from its
    own count), close ``env`` however training ends, evaluate the end, and keep the
    checkpoint ``checkpoints`` choose (if any); ``start``: when the job's clock started."""
    if checkpoints is not None and not fresh:
        checkpoints.begin_at(int(model.num_timesteps))
    try:
        model.learn(total_timesteps=total_steps, callback=callback,
                    reset_num_timesteps=fresh)
    finally:
        env.close()
    callback.evaluate_at_end()
    callback.disc.eval()
    selection = keep_chosen(checkpoints, model.policy, callback.disc)
    return AdversarialResult(model=model, discriminator=callback.disc, curve=callback.curve,
                             env_steps=int(model.num_timesteps),
                             seconds=time.perf_counter() - start, selection=selection)


class DemoBatches:
    """The demonstration transitions as the discriminator sees them, drawn ∝ weight (Eq. 7).

    With ``absorbing`` every transition whose s' ended its trajectory by termination
    (``terminal``) brings its two absorbing transitions, at its own weight."""

    def __init__(self, s: np.ndarray, s_next: np.ndarray, weights: np.ndarray | None,
                 terminal: np.ndarray | None, absorbing: bool,
                 rng: np.random.Generator) -> None:
        if absorbing and terminal is None:
            raise ValueError("terminal absorbing needs to know which demonstrations "
                             "terminated (demo_terminal)")
        s = np.ascontiguousarray(s, dtype=np.float32)
        s_next = np.ascontiguousarray(s_next, dtype=np.float32)
        w = np.ones(len(s)) if weights is None else np.asarray(weights, dtype=np.float64)
        tensors: Batch = (torch.from_numpy(s), torch.from_numpy(s_next))
        if absorbing:
            ends = np.flatnonzero(np.asarray(terminal, dtype=bool))
            tensors = with_absorbing_ends(*tensors, torch.from_numpy(s_next[ends]))
            w = np.concatenate([w, w[ends], w[ends]])
        self.tensors = tensors
        self.sampler = WeightedTransitionSampler(w, rng)

    def sample(self, batch: int) -> Batch:
        idx = torch.from_numpy(self.sampler.sample(batch))
        return tuple(t[idx] for t in self.tensors)


def policy_batch(s: np.ndarray, s_next: np.ndarray, ends: np.ndarray | None) -> Batch:
    """The policy's transitions as the discriminator sees them; ``ends`` (the states its
    terminated episodes ended in, with absorbing states only) bring their absorbing ones."""
    batch: Batch = (torch.from_numpy(np.ascontiguousarray(s, dtype=np.float32)),
                    torch.from_numpy(np.ascontiguousarray(s_next, dtype=np.float32)))
    if ends is None:
        return batch
    return with_absorbing_ends(*batch, torch.from_numpy(np.asarray(ends, dtype=np.float32)))


class DiscriminatorTrainer:
    """Gradient steps of D on demonstrations (label 0) against the policy (label 1), with the
    gradient penalty where ``grad_penalty`` > 0; Adam at ``lr``."""

    def __init__(self, disc: TransitionDiscriminator, demo: DemoBatches,
                 cfg: DiscriminatorConfig, rng: np.random.Generator) -> None:
        self.disc, self.demo, self.cfg, self.rng = disc, demo, cfg, rng
        self.opt = torch.optim.Adam(disc.parameters(), lr=cfg.lr)

    def step(self, policy: Batch, updates: int) -> float:
        """``updates`` steps, each on ``batch`` policy transitions drawn uniformly from
        ``policy`` and as many demonstrations drawn ∝ weight; the last cross-entropy (without
        the penalty, comparable with or without it)."""
        n = len(policy[0])
        batch = min(self.cfg.batch, n)
        bce = torch.tensor(float("nan"))
        for _ in range(updates):
            p_idx = torch.from_numpy(self.rng.integers(0, n, batch))
            demo_batch = self.demo.sample(batch)
            policy_part = tuple(t[p_idx] for t in policy)
            bce = discriminator_loss(self.disc, demo_batch, policy_part)
            loss = bce
            if self.cfg.grad_penalty:
                alpha = torch.from_numpy(self.rng.random((batch, 1), dtype=np.float32))
                loss = bce + self.cfg.grad_penalty * gradient_penalty(
                    self.disc, demo_batch, policy_part, alpha)
            self.opt.zero_grad()
            loss.backward()
            self.opt.step()
        return bce.item()


class AdversarialReward:
    """The policy's reward from the discriminator as it is now: per transition, clipped to
    ``reward_clip``; at a true termination the discounted return of the absorbing state that
    follows (DAC: gamma * (r(s_T, absorbing) + gamma / (1 - gamma) * r(absorbing,
    absorbing))), so ending early is worth exactly what the demonstrations' ends teach."""

    def __init__(self, disc: TransitionDiscriminator, cfg: DiscriminatorConfig,
                 gamma: float) -> None:
        self.disc, self.cfg, self.gamma = disc, cfg, gamma

    def transition(self, s: np.ndarray, s_next: np.ndarray) -> np.ndarray:
        clip = self.cfg.reward_clip
        return np.clip(self.disc.reward(s, s_next, self.cfg.reward), -clip, clip)

    def terminal(self, s_end: np.ndarray) -> np.ndarray:
        n = len(s_end)
        ones = np.ones(n, np.float32)
        into = self.disc.reward(s_end, s_end, self.cfg.reward, np.zeros(n, np.float32), ones)
        stay = self.disc.reward(s_end, s_end, self.cfg.reward, ones, ones)
        clip = self.cfg.reward_clip
        return self.gamma * (np.clip(into, -clip, clip)
                             + self.gamma / (1 - self.gamma) * np.clip(stay, -clip, clip))


class ImitationCallback(BaseCallback):
    """What every generator's training reports: every ``eval_every`` env steps the evaluator
    (true reward, evaluation only) on a separate env, its row also holding ``seconds``, the
    training time so far without the evaluations; progress lines with the discriminator's
    last loss and the last evaluation."""

    def __init__(self, disc: TransitionDiscriminator, evaluator: Evaluator | None,
                 eval_every: int, progress: Progress | None, start: float,
                 checkpoints: Checkpoints | None = None) -> None:
        super().__init__()
        self.disc, self.checkpoints = disc, checkpoints
        self.start, self.eval_seconds = start, 0.0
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

    def evaluate_at_end(self) -> None:
        """The end of training, unless the last step just evaluated it."""
        if self.eval_every and (not self.curve
                                or self.curve[-1]["step"] != self.model.num_timesteps):
            self._evaluate()

    def report(self) -> None:
        if self.progress is not None:
            info = {"disc_loss": self.last_loss}
            if self.curve:
                info.update({k: v for k, v in self.curve[-1].items()
                             if k not in ("step", "seconds") and np.isscalar(v)})
            self.progress(int(self.num_timesteps), info)
