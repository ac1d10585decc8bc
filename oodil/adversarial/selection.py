"""Which policy of a GAIL run is kept, without the true reward or any label.

``imitate.select: last`` keeps the policy at the end of training. ``closest_length`` keeps
the checkpoint whose deterministic episodes last as long as the demonstrations do:

- every ``checkpoint_every`` env steps from the first ``checkpoint_every`` on (so the untrained
  policy is never a candidate; a fine-tuned run's starting policy is) and at the last rollout,
  the deterministic policy plays ``LENGTH_EPISODES`` episodes in the target on selection seeds
  that no evaluation uses, and their mean length (each capped at the longest demonstration's)
  is recorded, with the env steps it cost; the reward is never read;
- the kept checkpoint is the one whose mean length is closest to the demonstrations' mean
  trajectory length, each trajectory weighed by the square of its mean weight (ties: the later
  checkpoint): for 0/1 and equal weights the plain mean of the trajectories kept, and under
  graded weights nearest the ones trusted most (docs/protocol.md, the length reference).
  Nothing is held out: the discriminator never learns from lengths.

``closest_states`` probes the same way and, among the checkpoints whose mean length is within
``LENGTH_TIE`` of the closest one's (as a share of the demonstrations' length), keeps the one
whose episodes visit states closest to the demonstrations': per state dimension, the
1-Wasserstein distance between the probes' states and ``STATE_SAMPLE`` demonstration states
drawn ∝ weight, in the demonstrations' standard deviations, averaged over dimensions (ties:
the later checkpoint). Where every checkpoint lasts the time limit it decides what length
cannot, and it tells a policy that stands still for the demonstrations' length from one that
moves as they do.

``closest_ends`` probes the same way and keeps the checkpoint whose episodes end where the
demonstrations end: the same distance as ``closest_states``' between the state before each
probe episode's last step and the state before each demonstration trajectory's last
transition (drawn ∝ the trajectory's weight), in the standard deviations of all the
demonstrations' states (ties: the later checkpoint). Where the task is to bring the world to
a state (a box at a goal) it tells an episode that ends there from one that stops, drops the
box or runs out of time, whatever its length.

``least_distinguishable`` keeps the checkpoint whose own rollouts a fresh classifier tells
apart least well from held-out demonstrations (a classifier two-sample test):

- a share ``holdout`` of the demonstration trajectories is held out of the GAIL's batches;
- at the same checkpoints the policy's parameters and a sample of the rollout they just
  collected (the training rollout: no extra env steps) are kept;
- at the end, per checkpoint, a gradient-boosted classifier is fitted on half of (held-out
  demonstrations drawn ∝ the method's weights, the checkpoint's transitions), features (s,
  s' − s), and its ROC-AUC on the other half is the checkpoint's score; the lowest score wins
  (ties: the later checkpoint).

Each checkpoint gets its own classifier of the same capacity and data size, so scores are
comparable across checkpoints, unlike the GAIL's own discriminator, which changes as it trains.
The true reward appears nowhere: only states of the demonstrations and of the rollouts.
The transfer stage's ``transfer.select`` applies the same rule to each cluster's GAIL and
reads the discriminator of the kept checkpoint as D_k (the authors keep the best-return
checkpoint, which needs the reward).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
import torch

SAMPLE = 4096  # transitions per side of each two-sample test
LENGTH_EPISODES = 10  # deterministic episodes per checkpoint under closest_length / _states
STATE_SAMPLE = 16384  # demonstration states drawn ∝ weight for closest_states' distances
LENGTH_TIE = 0.01  # closest_states: length gaps within this of the smallest count as a tie
SELECT_SEED = 2_000_000_000  # their first seed, + 1000 per run seed: no evaluation's seeds
MakeEnv = Callable[[int], object]  # n -> a vector env of n copies of the target


def lowest_later(scores: Sequence[float], candidates: Iterable[int] | None = None) -> int:
    """The index of the lowest score among ``candidates`` (every index where None); ties go to
    the later checkpoint."""
    indices = range(len(scores)) if candidates is None else candidates
    return min(indices, key=lambda i: (scores[i], -i))


def length_gaps(lengths: Sequence[float], reference: float) -> list[float]:
    """Each checkpoint's mean episode length's distance to ``reference``, as a share of it."""
    return [abs(float(n) - reference) / reference for n in lengths]


def holdout_mask(traj: np.ndarray, share: float, seed: int) -> np.ndarray:
    """Per transition: its trajectory is among the ``share`` of trajectories held out (at least
    one, and at least one kept), drawn with ``seed``."""
    ids = np.unique(traj)
    if len(ids) < 2:
        raise ValueError("imitate.select least_distinguishable holds trajectories out and "
                         "needs at least 2 demonstration trajectories")
    n = min(len(ids) - 1, max(1, round(share * len(ids))))
    held = np.random.default_rng(seed).choice(ids, size=n, replace=False)
    return np.isin(traj, held)


def features(s: np.ndarray, s_next: np.ndarray) -> np.ndarray:
    return np.concatenate([s, s_next - s], axis=1).astype(np.float64)


@dataclass(frozen=True)
class Probe:
    """What the deterministic episodes of one checkpoint showed, the reward unread."""

    lengths: np.ndarray  # (episodes,) steps until each ended, terminated or truncated
    visited: np.ndarray  # (n, d) every state visited before an episode's last step
    ends: np.ndarray  # (episodes, d) each episode's state before its last step


def probe_episodes(act: Callable[[np.ndarray], np.ndarray], make_env: MakeEnv,
                   episodes: int, seed: int) -> Probe:
    """``episodes`` episodes of one copy of a vector env each, seeded with ``seed``, driven
    by ``act``; the reward is never read."""
    from contextlib import closing

    env = make_env(episodes)
    with closing(env):
        obs, _ = env.reset(seed=seed)
        lengths = np.zeros(episodes, dtype=np.int64)
        running = np.ones(episodes, dtype=bool)
        visited = []
        ends = np.array(obs, dtype=np.float64, copy=True)
        while running.any():
            visited.append(np.asarray(obs)[running])
            ends[running] = np.asarray(obs)[running]
            obs, _, terminated, truncated, _ = env.step(act(obs))
            lengths[running] += 1
            running &= ~(np.asarray(terminated) | np.asarray(truncated))
    return Probe(lengths, np.concatenate(visited), ends)


@dataclass(frozen=True)
class StateGap:
    """How far a policy's visited states lie from the demonstrations': per dimension, the
    1-Wasserstein distance to ``demo`` (states drawn ∝ weight), over ``std`` (theirs, with
    a floor), averaged over dimensions."""

    demo: np.ndarray  # (n, d) demonstration states drawn ∝ weight
    std: np.ndarray  # (d,)

    @classmethod
    def of(cls, s: np.ndarray, weights: np.ndarray | None, seed: int,
           std: np.ndarray | None = None) -> StateGap:
        """Against states ``s`` drawn ∝ ``weights``, in ``std`` (default: the draw's)."""
        w = np.ones(len(s)) if weights is None else np.asarray(weights, dtype=np.float64)
        if not w.sum() > 0:
            raise ValueError("closest_states: every demonstration weighs 0")
        rng = np.random.default_rng(seed)
        demo = np.asarray(s, dtype=np.float64)[rng.choice(len(w), size=STATE_SAMPLE,
                                                          p=w / w.sum())]
        return cls(demo, np.maximum(demo.std(axis=0) if std is None else std, 1e-6))

    @classmethod
    def of_ends(cls, s: np.ndarray, weights: np.ndarray | None, traj: np.ndarray,
                seed: int) -> StateGap:
        """Against the state before each trajectory's last transition, drawn ∝ the
        trajectory's mean weight, in the standard deviations of all of ``s`` drawn ∝
        ``weights`` (an end state's own spread can be nil in a dimension)."""
        w = np.ones(len(s)) if weights is None else np.asarray(weights, dtype=np.float64)
        _, index, lengths = np.unique(traj, return_inverse=True, return_counts=True)
        last = np.flatnonzero(np.r_[index[1:] != index[:-1], True])  # each run's last row
        traj_w = np.bincount(index, weights=w) / lengths
        return cls.of(np.asarray(s)[last], traj_w[index[last]], seed,
                      std=cls.of(s, w, seed).std)

    def __call__(self, states: np.ndarray) -> float:
        from scipy.stats import wasserstein_distance

        states = np.asarray(states, dtype=np.float64)
        return float(np.mean([wasserstein_distance(states[:, j], self.demo[:, j])
                              / self.std[j] for j in range(self.demo.shape[1])]))


def demonstration_length(traj: np.ndarray, weights: np.ndarray | None) -> tuple[float, int]:
    """(mean trajectory length in transitions, each trajectory weighed by the square of its
    mean transition weight; the longest weighed trajectory's length), from one trajectory index
    per transition."""
    _, index, lengths = np.unique(traj, return_inverse=True, return_counts=True)
    w = np.ones(len(traj)) if weights is None else np.asarray(weights, dtype=np.float64)
    traj_w = np.bincount(index, weights=w) / lengths
    if not traj_w.sum() > 0:
        raise ValueError("closest_length: every demonstration weighs 0")
    square = (traj_w / traj_w.max()) ** 2  # scaled first: tiny weights do not underflow
    return float((lengths * square).sum() / square.sum()), int(lengths[traj_w > 0].max())


def two_sample_auc(demo: np.ndarray, policy: np.ndarray, seed: int) -> float:
    """Held-out ROC-AUC of a classifier told demo (1) from policy (0) rows; 0.5 = alike."""
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.metrics import roc_auc_score
    from sklearn.model_selection import train_test_split

    x = np.concatenate([demo, policy])
    y = np.concatenate([np.ones(len(demo)), np.zeros(len(policy))])
    x_fit, x_test, y_fit, y_test = train_test_split(x, y, test_size=0.5, random_state=seed,
                                                    stratify=y)
    clf = HistGradientBoostingClassifier(max_iter=100, random_state=seed)
    clf.fit(x_fit, y_fit)
    return float(roc_auc_score(y_test, clf.predict_proba(x_test)[:, 1]))


@dataclass
class Checkpoints:
    """The checkpoints of one GAIL run and what judges them: held-out demonstrations
    (``demo``), or the demonstrations' length (``probe``, ``reference_length``)."""

    demo: np.ndarray | None  # held-out demonstration features, drawn ∝ weight (SAMPLE rows)
    every: int  # env steps between checkpoints
    total: int  # the run's env steps: the rollout reaching them is the last checkpoint
    seed: int
    steps: list[int] = field(default_factory=list)
    states: list[dict] = field(default_factory=list)
    samples: list[np.ndarray] = field(default_factory=list)
    next_step: int | None = None  # the next checkpoint's step (None: ``every``)
    keep_discriminator: bool = False  # also keep the discriminator of each checkpoint
    discriminators: list[dict] = field(default_factory=list)
    rule: str = "least_distinguishable"  # the selection rule's name, for the record
    probe: Callable[[Callable[[np.ndarray], np.ndarray]], Probe
                    ] | None = None  # act -> its deterministic episodes: closest_*
    reference_length: float = 0.0  # the demonstrations' weighted mean length
    length_cap: int = 0  # the longest demonstration's length: longer episodes count as it
    # (0: uncapped)
    lengths: list[float] = field(default_factory=list)  # per checkpoint: mean capped length
    probe_steps: int = 0  # env steps the probes cost
    judge: str = "length"  # what the probes are judged by: length | states | ends
    state_gap: StateGap | None = None  # states / ends: judges the probes' visited / end states
    gaps: list[float] = field(default_factory=list)  # per checkpoint: its state (end) gap

    @classmethod
    def from_holdout(cls, s: np.ndarray, s_next: np.ndarray, weights: np.ndarray,
                     every: int, total: int, seed: int,
                     keep_discriminator: bool = False) -> Checkpoints:
        w = np.asarray(weights, dtype=np.float64)
        if not w.sum() > 0:
            raise ValueError("the held-out demonstrations all weigh 0; raise imitate.holdout")
        rng = np.random.default_rng(seed)
        idx = rng.choice(len(w), size=min(SAMPLE, len(w)), p=w / w.sum())
        return cls(features(s[idx], s_next[idx]), every, total, seed,
                   keep_discriminator=keep_discriminator)

    @classmethod
    def held_out(cls, s: np.ndarray, s_next: np.ndarray, weights: np.ndarray,
                 held: np.ndarray, every: int, total: int, seed: int,
                 keep_discriminator: bool = False) -> tuple[np.ndarray, Checkpoints]:
        """The GAIL's training weights (0 on the ``held`` transitions) and the checkpoints
        that the held-out transitions judge."""
        held = np.asarray(held, dtype=bool)
        w = np.asarray(weights, dtype=np.float64)
        checkpoints = cls.from_holdout(s[held], s_next[held], w[held], every, total, seed,
                                       keep_discriminator)
        return np.where(held, 0.0, w), checkpoints

    def __post_init__(self) -> None:
        if self.next_step is None:  # the first checkpoint comes after ``every`` env steps:
            self.next_step = self.every  # the untrained policy is never a candidate

    def due(self, step: int) -> bool:
        return step >= self.next_step or step >= self.total

    def begin_at(self, step: int) -> None:
        """Count this run's ``every`` and ``total`` from ``step``: a fine-tuned policy's
        step counter goes on from its own, so its first checkpoint is the first rollout
        after ``step`` and its last the one reaching ``step + total``."""
        self.next_step, self.total = step, step + self.total

    def record(self, step: int, policy: torch.nn.Module, s: np.ndarray,
               s_next: np.ndarray, discriminator: torch.nn.Module | None = None) -> None:
        """Keep the policy's parameters (and, with ``keep_discriminator``, the
        discriminator's as it judged that rollout), a sample of the rollout they collected
        (with held-out demonstrations to test it against) and, with a ``probe``, the mean
        length of the policy's deterministic episodes."""
        self.steps.append(int(step))
        self.states.append({k: v.detach().clone() for k, v in policy.state_dict().items()})
        if self.keep_discriminator:
            if discriminator is None:
                raise ValueError("keep_discriminator: record() needs the discriminator")
            self.discriminators.append({k: v.detach().clone()
                                        for k, v in discriminator.state_dict().items()})
        if self.demo is not None:  # the two-sample test's side of this checkpoint
            rng = np.random.default_rng(self.seed + len(self.steps))
            idx = rng.choice(len(s), size=min(SAMPLE, len(s)), replace=False)
            self.samples.append(features(s[idx], s_next[idx]))
        if self.probe is not None:
            probe = self.probe(lambda o: policy.predict(o, deterministic=True)[0])
            lengths = probe.lengths
            capped = np.minimum(lengths, self.length_cap) if self.length_cap else lengths
            self.lengths.append(float(capped.mean()))
            self.probe_steps += int(lengths.sum())
            if self.state_gap is not None:
                self.gaps.append(self.state_gap(probe.ends if self.judge == "ends"
                                                else probe.visited))
        while self.next_step <= step:
            self.next_step += self.every

    def choose(self) -> tuple[int, list[dict]]:
        """(index of the kept checkpoint, [{step, distinguishability}] per checkpoint;
        with a ``probe``: [{step, episode_length, length_gap}], and ``state_gap`` (judged by
        states) or ``end_gap`` (by ends) in each row)."""
        if not self.steps:
            raise ValueError("no checkpoint was recorded")
        if self.probe is not None:
            gaps = length_gaps(self.lengths, self.reference_length)
            rows = [{"step": step, "episode_length": round(n, 1), "length_gap": round(gap, 4)}
                    for step, n, gap in zip(self.steps, self.lengths, gaps, strict=True)]
            if self.judge == "length":
                return lowest_later(gaps), rows
            candidates = (None if self.judge == "ends" else  # states: among the length ties
                          [i for i, gap in enumerate(gaps) if gap <= min(gaps) + LENGTH_TIE])
            column = "end_gap" if self.judge == "ends" else "state_gap"
            for row, gap in zip(rows, self.gaps, strict=True):
                row[column] = round(gap, 4)
            return lowest_later(self.gaps, candidates), rows
        scores = [two_sample_auc(self.demo, sample, self.seed) for sample in self.samples]
        rows = [{"step": step, "distinguishability": round(score, 4)}
                for step, score in zip(self.steps, scores, strict=True)]
        return lowest_later(scores), rows


@dataclass(frozen=True)
class KeepLast:
    """``select: last``: the policy (and discriminator) at the end of training; nothing is
    held out and no checkpoint kept."""

    name: ClassVar[str] = "last"

    @classmethod
    def from_settings(cls, checkpoint_every: int, holdout: float) -> KeepLast:
        return cls()

    def held_out(self, traj: np.ndarray, seed: int) -> np.ndarray | None:
        return None

    def checkpoints(self, s: np.ndarray, s_next: np.ndarray, weights: np.ndarray | None,
                    held: np.ndarray | None, total: int, seed: int,
                    keep_discriminator: bool = False, traj: np.ndarray | None = None,
                    make_env: MakeEnv | None = None) -> tuple[np.ndarray | None, None]:
        return weights, None


@dataclass(frozen=True)
class LeastDistinguishable:
    """``select: least_distinguishable``: a share ``holdout`` of the trajectories held out, a
    checkpoint every ``checkpoint_every`` env steps, the least distinguishable one kept."""

    checkpoint_every: int
    holdout: float = 0.1
    name: ClassVar[str] = "least_distinguishable"

    @classmethod
    def from_settings(cls, checkpoint_every: int, holdout: float) -> LeastDistinguishable:
        return cls(checkpoint_every, holdout)

    def held_out(self, traj: np.ndarray, seed: int) -> np.ndarray | None:
        return holdout_mask(traj, self.holdout, seed)

    def checkpoints(self, s: np.ndarray, s_next: np.ndarray, weights: np.ndarray | None,
                    held: np.ndarray | None, total: int, seed: int,
                    keep_discriminator: bool = False, traj: np.ndarray | None = None,
                    make_env: MakeEnv | None = None) -> tuple[np.ndarray, Checkpoints]:
        """The GAIL's training weights (0 on the held-out transitions) and the checkpoints
        handed to ``train_gail``."""
        if held is None:
            raise ValueError("least_distinguishable needs the held-out transitions")
        w = np.ones(len(s)) if weights is None else weights
        w, checkpoints = Checkpoints.held_out(s, s_next, w, held, self.checkpoint_every, total,
                                              seed, keep_discriminator)
        checkpoints.rule = self.name
        return w, checkpoints


@dataclass(frozen=True)
class _ProbingRule:
    """The closest_* rules: a checkpoint every ``checkpoint_every`` env steps, probed on the
    target and judged by ``judge`` against the weighted demonstrations (``Checkpoints``);
    the probes need each transition's trajectory (``traj``) and the target (``make_env``)."""

    checkpoint_every: int
    name: ClassVar[str]
    judge: ClassVar[str]  # length | states | ends

    @classmethod
    def from_settings(cls, checkpoint_every: int, holdout: float) -> _ProbingRule:
        return cls(checkpoint_every)

    def held_out(self, traj: np.ndarray, seed: int) -> np.ndarray | None:
        return None

    def checkpoints(self, s: np.ndarray, s_next: np.ndarray, weights: np.ndarray | None,
                    held: np.ndarray | None, total: int, seed: int,
                    keep_discriminator: bool = False, traj: np.ndarray | None = None,
                    make_env: MakeEnv | None = None
                    ) -> tuple[np.ndarray | None, Checkpoints]:
        if traj is None or make_env is None:
            raise ValueError(f"{self.name} needs each transition's trajectory and the target")
        reference, cap = demonstration_length(traj, weights)
        state_gap = None
        if self.judge == "states":
            state_gap = StateGap.of(s, weights, seed)
        elif self.judge == "ends":
            state_gap = StateGap.of_ends(s, weights, traj, seed)
        return weights, Checkpoints(
            None, self.checkpoint_every, total, seed, keep_discriminator=keep_discriminator,
            rule=self.name, probe=_probe(make_env, seed), reference_length=reference,
            length_cap=cap, judge=self.judge, state_gap=state_gap)


@dataclass(frozen=True)
class ClosestLength(_ProbingRule):
    """``select: closest_length``: the checkpoint whose deterministic episodes' mean length is
    closest to the demonstrations' kept."""

    name: ClassVar[str] = "closest_length"
    judge: ClassVar[str] = "length"


@dataclass(frozen=True)
class ClosestStates(_ProbingRule):
    """``select: closest_states``: of the checkpoints whose deterministic episodes last as
    long as the demonstrations (within ``LENGTH_TIE``), the one whose states lie closest to
    theirs (``StateGap``) kept."""

    name: ClassVar[str] = "closest_states"
    judge: ClassVar[str] = "states"


@dataclass(frozen=True)
class ClosestEnds(_ProbingRule):
    """``select: closest_ends``: the checkpoint whose deterministic episodes end in states
    closest to the demonstrations' end states (``StateGap.of_ends``) kept."""

    name: ClassVar[str] = "closest_ends"
    judge: ClassVar[str] = "ends"


def _probe(make_env: MakeEnv, seed: int
           ) -> Callable[[Callable[[np.ndarray], np.ndarray]], Probe]:
    """The closest_* rules' probe of one run: ``LENGTH_EPISODES`` deterministic episodes on
    the run's selection seeds."""
    return lambda act: probe_episodes(act, make_env, LENGTH_EPISODES, SELECT_SEED + 1000 * seed)


Selection = KeepLast | LeastDistinguishable | ClosestLength | ClosestStates | ClosestEnds
KEEP_LAST = KeepLast()  # the default rule
RULES: dict[str, type[Selection]] = {
    rule.name: rule for rule in (KeepLast, LeastDistinguishable, ClosestLength, ClosestStates,
                                 ClosestEnds)}


def selection_rule(name: str, checkpoint_every: int = 0, holdout: float = 0.1) -> Selection:
    """The rule ``imitate.select`` / ``transfer.select`` names (checked by the settings), with
    its settings: chosen once, then handed to the jobs and the trainer."""
    return RULES[name].from_settings(checkpoint_every, holdout)
