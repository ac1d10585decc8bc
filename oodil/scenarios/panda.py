"""The Panda scenario (§5.3, Appendix C.4): scripted pushes by arms with other joints disabled.

Every demonstrator is a handmade rule, as in the paper, driven through a Cartesian controller
(damped least squares on the linear Jacobian of the arm's *enabled* joints only), so each arm
follows the same Cartesian plan its own way, or fails where its joints cannot:

* ``straight``: from the start pose straight to a point behind the box, then push it along
  y = 0 to the goal;
* ``left`` / ``right``: swing the hand out to y = +/- ``SWING_WIDTH`` at ``SWING_LIFT`` height,
  come back behind the box, then push the same way. These are the modes an arm with a base
  (joint 1) or upper-arm (joint 3) rotation can take and the target arm (1 and 3 disabled)
  cannot.

Only episodes that reach the goal in the demonstrator's own arm are kept, as for any expert.
``transferable`` is decided by replay, never from the source's name: the target arm starts from
the demonstration's first state (its own disabled joints at home) and tracks the demonstrated
end-effector path step by step (``replay_errors``); the demonstration is transferable when the
hand stays within ``TRACK_TOLERANCE`` of it and the box ends within ``BOX_TOLERANCE`` of where it
ended in the demonstration.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from oodil.data.demos import Demonstrations
from oodil.envs.panda import (
    ARM_JOINTS,
    FRAME_SKIP,
    GOAL_X,
    MAX_EPISODE_STEPS,
    MAX_JOINT_SPEED,
    SIM_DT,
    PandaPushEnv,
    damped_least_squares,
)
from oodil.scenarios.base import (
    EVAL_SEED,
    StepsPerSource,
    check_fraction,
    check_keys,
    demo_amount,
    find_source,
)

if TYPE_CHECKING:
    from gymnasium.vector import VectorEnv

    from oodil.config.settings import ExpertConfig

OBS_DIM = 6  # end-effector xyz, box xyz

APPROACH_BEHIND = 0.07  # metres behind the box's centre before pushing
PUSH_HEIGHT = 0.03  # the end effector's height while pushing
CARTESIAN_GAIN = 4.0  # 1/s: the rule's desired velocity per metre of error
MAX_CARTESIAN_SPEED = 0.25  # m/s, the rule's
APPROACH_TOLERANCE = 0.01
SWING_WIDTH = (0.12, 0.18)  # the swing's lateral reach, drawn per episode (metres)
SWING_LIFT = 0.10  # the swing's height
SWING_TOLERANCE = 0.02
TRACK_MAX_SPEED = 0.6  # m/s: the replay may move faster than the rule, to keep up
TRACK_TOLERANCE = 0.025  # metres: the largest hand error a reproduced demonstration shows
BOX_TOLERANCE = 0.02  # metres: the box's end point, replay vs demonstration
RULES = ("straight", "left", "right")


def cartesian_action(env: PandaPushEnv, target: np.ndarray, gain: float = CARTESIAN_GAIN,
                     max_speed: float = MAX_CARTESIAN_SPEED) -> np.ndarray:
    """The action that moves the end effector towards ``target`` (damped least squares)."""
    v = gain * (np.asarray(target) - env.ee_position())
    speed = np.linalg.norm(v)
    if speed > max_speed:
        v *= max_speed / speed
    dq = damped_least_squares(env.ee_jacobian(), v)
    return np.clip(dq / MAX_JOINT_SPEED, -1.0, 1.0).astype(np.float32)


class ScriptedPush:
    """One rule (``straight``, ``left`` or ``right``): optional swing, behind the box, push."""

    def __init__(self, rule: str = "straight", rng: np.random.Generator | None = None) -> None:
        if rule not in RULES:
            raise ValueError(f"unknown Panda rule {rule!r}; rules: {', '.join(RULES)}")
        self.side = {"straight": 0, "left": 1, "right": -1}[rule]
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.reset()

    def reset(self) -> None:
        self.stage = 0 if self.side else 1  # 0 swing, 1 behind the box, 2 push
        self.width = float(self.rng.uniform(*SWING_WIDTH))
        self.line_y = 0.0

    def __call__(self, env: PandaPushEnv) -> np.ndarray:
        box, ee = env.box_position(), env.ee_position()
        swing = np.array([box[0] - 0.12, self.side * self.width, SWING_LIFT])
        behind = np.array([box[0] - APPROACH_BEHIND, box[1], PUSH_HEIGHT])
        if self.stage == 0 and np.linalg.norm(ee - swing) < SWING_TOLERANCE:
            self.stage = 1
        if self.stage == 1 and np.linalg.norm(ee - behind) < APPROACH_TOLERANCE:
            self.stage, self.line_y = 2, float(box[1])
        if self.stage < 2:
            return cartesian_action(env, swing if self.stage == 0 else behind)
        return cartesian_action(env, np.array([GOAL_X, self.line_y, PUSH_HEIGHT]))


def run_episode(env: PandaPushEnv, rule: ScriptedPush, seed: int
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """One rule episode: (obs (T+1, 6), sim_state (T+1, k), 7-joint velocity command (T, 7),
    reward (T,), success)."""
    obs, _ = env.reset(seed=seed)
    rule.reset()
    observations, states, actions, rewards = [obs], [env.sim_state], [], []
    info: dict = {}
    done = False
    while not done:
        a = rule(env)
        obs, r, terminated, truncated, info = env.step(a)
        full = np.zeros(ARM_JOINTS, dtype=np.float32)
        full[env.enabled] = a * MAX_JOINT_SPEED
        observations.append(obs)
        states.append(env.sim_state)
        actions.append(full)
        rewards.append(r)
        done = terminated or truncated
    return (np.asarray(observations), np.asarray(states), np.asarray(actions),
            np.asarray(rewards, dtype=np.float32), bool(info.get("success", False)))


def replay_errors(target: PandaPushEnv, obs: np.ndarray, sim_state: np.ndarray
                  ) -> tuple[float, float]:
    """Replay a demonstration on the ``target`` arm: (largest hand error along the path, the
    box's end-point error), in metres. The target starts from the demonstration's first state
    with its own disabled joints where it holds them, and each step aims at the next
    demonstrated hand position (reaching it in one control step if its joints allow)."""
    start = np.array(sim_state[0], dtype=np.float64)
    start[target.fixed] = target.home[target.fixed]
    start[ARM_JOINTS:2 * ARM_JOINTS][target.fixed] = 0.0
    o, _ = target.reset(options={"state": start})
    hand_error = 0.0
    for t in range(1, len(obs)):
        o, _, terminated, truncated, _ = target.step(cartesian_action(
            target, obs[t, :3], gain=1.0 / (FRAME_SKIP * SIM_DT), max_speed=TRACK_MAX_SPEED))
        hand_error = max(hand_error, float(np.linalg.norm(o[:3] - obs[t, :3])))
        if terminated or truncated:
            break
    return hand_error, float(np.linalg.norm(o[3:] - obs[-1, 3:]))


def is_reproducible(hand_error: float, box_error: float) -> bool:
    return hand_error <= TRACK_TOLERANCE and box_error <= BOX_TOLERANCE


def joints_name(disabled: tuple[int, ...]) -> str:
    return "joints_" + "_".join(str(j) for j in disabled) if disabled else "no_joints"


@dataclass(frozen=True)
class PandaSource:
    """One demonstrator arm: its disabled joints, its rule and its interaction steps."""

    name: str
    disabled: tuple[int, ...]
    rule: str
    steps: int
    held: tuple[tuple[int, float], ...] = ()  # (joint, angle) for joints held off HOME

    @property
    def dynamics(self) -> dict:
        out: dict = {"disabled": list(self.disabled), "rule": self.rule}
        if self.held:
            out["held"] = {str(j): a for j, a in self.held}
        return out

    def make_env(self, max_episode_steps: int = MAX_EPISODE_STEPS) -> PandaPushEnv:
        return PandaPushEnv(self.disabled, max_episode_steps, held=dict(self.held))


def generate_source(source: PandaSource, target: tuple[int, ...], seed: int,
                    first_traj_id: int = 0, on_steps: Callable[[int], None] | None = None,
                    max_episode_steps: int = MAX_EPISODE_STEPS,
                    min_length: int = 1) -> Demonstrations:
    """Successful rule episodes of at least ``min_length`` states of one arm until
    ``source.steps`` transitions, each flagged ``transferable`` by replay on the target
    arm."""
    env = source.make_env(max_episode_steps)
    target_env = PandaPushEnv(target, max_episode_steps)
    rule = ScriptedPush(source.rule, np.random.default_rng([seed, 1]))
    parts: list[dict[str, np.ndarray]] = []
    total, episode, failures = 0, 0, 0
    try:
        while total < source.steps:
            obs, states, actions, rewards, ok = run_episode(env, rule, seed * 1_000_003 + episode)
            episode += 1
            if not ok or len(obs) < min_length:
                failures += 1
                if failures >= 10 and not parts:
                    raise RuntimeError(f"the rule '{source.rule}' of source {source.name} "
                                       f"(joints {list(source.disabled)} disabled) never "
                                       f"reaches the goal in {failures} episodes of at least "
                                       f"{min_length} states")
                continue
            hand, box = replay_errors(target_env, obs, states)
            parts.append({"obs": obs, "sim_state": states,
                          "action": np.vstack([actions, np.full((1, ARM_JOINTS), np.nan)]),
                          "reward": np.append(rewards, np.nan).astype(np.float32),
                          "transferable": np.array(is_reproducible(hand, box))})
            n = len(obs) - 1
            if on_steps is not None:
                on_steps(min(n, source.steps - total))
            total += n
    finally:
        env.close()
        target_env.close()
    return Demonstrations.from_episodes(parts, source.name, first_traj_id)


@dataclass(frozen=True)
class PandaTarget:
    """The target arm's push environment (its disabled joints), as a picklable recipe."""

    disabled: tuple[int, ...]
    max_episode_steps: int

    def make(self, n: int) -> VectorEnv:
        from oodil.envs.panda import PandaVectorEnv

        return PandaVectorEnv(n, self.disabled, self.max_episode_steps)


@dataclass(frozen=True)
class PandaScenario(StepsPerSource):
    """The target arm (its disabled joints) and the demonstrator arms of the pool."""

    target: tuple[int, ...]
    sources: tuple[PandaSource, ...]
    max_episode_steps: int = MAX_EPISODE_STEPS
    name: str = "panda"

    @classmethod
    def from_params(cls, p: dict, fraction: float = 1.0) -> PandaScenario:
        """From the ``panda`` block of params.yaml; ``fraction`` scales every source's steps."""
        check_fraction(fraction)
        check_keys(p, {"target", "sources", "max_episode_steps"}, "panda")
        sources = tuple(
            PandaSource(name, tuple(sorted(int(j) for j in s["disabled"])), str(s["rule"]),
                        demo_amount(s["steps"], fraction, f"panda.sources.{name}.steps"),
                        tuple(sorted((int(j), float(a)) for j, a in
                                     (s.get("held") or {}).items())))
            for name, s in p["sources"].items())
        for s in sources:
            if s.rule not in RULES:
                raise ValueError(f"panda.sources.{s.name}.rule must be one of "
                                 f"{', '.join(RULES)}, got {s.rule!r}")
        return cls(tuple(sorted(int(j) for j in p["target"]["disabled"])), sources,
                   int(p["max_episode_steps"]))

    @property
    def obs_dim(self) -> int:
        return OBS_DIM

    def source(self, name: str) -> PandaSource:
        return find_source(self.sources, name, "panda")

    def target_env(self, max_episode_steps: int | None = None) -> PandaTarget:
        return PandaTarget(self.target, self.max_episode_steps if max_episode_steps is None
                           else max_episode_steps)

    def generate(self, seed: int, experts_dir: Path | None = None,
                 on_steps: Callable[[int], None] | None = None, min_length: int = 1
                 ) -> tuple[Demonstrations, dict]:
        """The scripted pushes of every source arm (no experts to read); source ``i`` of pool
        ``seed`` draws its episodes from seed ``100 seed + i``."""
        parts, next_id = [], 0
        for i, src in enumerate(self.sources):
            part = generate_source(src, self.target, seed * 100 + i, next_id, on_steps,
                                   self.max_episode_steps, min_length)
            next_id += part.n_trajectories
            parts.append(part)
        demos = Demonstrations.concatenate(parts)
        demos.metadata.update({"oodil.scenario": "panda", "oodil.env_id": "oodil/PandaPush-v0",
                               "oodil.obs_names": "ee_x,ee_y,ee_z,box_x,box_y,box_z"})
        return demos, self.describe()

    def describe(self) -> dict:
        return {"target": {"disabled": list(self.target)},
                "sources": {s.name: {**s.dynamics, "requested_steps": s.steps}
                            for s in self.sources}}

    expert_files = ()  # a rule: nothing saved

    def demonstrator_record(self, name: str, cfg: ExpertConfig, seed: int | None) -> dict:
        """expert.json's description of source ``name``'s scripted push, without its
        evaluation."""
        return {"source": name, "kind": "rule", **self.source(name).dynamics}

    def train_demonstrator(self, name: str, cfg: ExpertConfig, seed: int, out: Path) -> dict:
        """Nothing to train: the scripted push, evaluated on its own arm."""
        return {**self.demonstrator_record(name, cfg, seed),
                "evaluation": evaluate_rule(self.source(name), cfg.eval_episodes,
                                            EVAL_SEED + seed, self.max_episode_steps)}

    def plot_demos(self, demos: Demonstrations, path: Path) -> None:
        """The hand's paths over a frame of the target arm at its start."""
        from oodil.scenarios.figures import plot_panda_demos

        env = PandaPushEnv(self.target)
        try:
            env.reset(seed=0)
            plot_panda_demos(demos, env.render(), GOAL_X, path)
        finally:
            env.close()

    def plot_weights(self, demos: Demonstrations, traj_weight: dict[str, np.ndarray],
                     path: Path) -> None:
        from oodil.scenarios.figures import plot_source_weights

        plot_source_weights(demos, traj_weight, path)


def evaluate_rule(source: PandaSource, episodes: int, seed: int,
                  max_episode_steps: int = MAX_EPISODE_STEPS) -> dict:
    """The rule on its own arm: return and success over ``episodes`` (failures included)."""
    from oodil.scenarios.experts import return_summary

    env = source.make_env(max_episode_steps)
    rule = ScriptedPush(source.rule, np.random.default_rng([seed, 2]))
    returns, lengths, success = [], [], []
    try:
        for ep in range(episodes):
            obs, _, _, rewards, ok = run_episode(env, rule, seed + ep)
            returns.append(float(rewards.sum()))
            lengths.append(len(obs) - 1)
            success.append(ok)
    finally:
        env.close()
    return {**return_summary(np.asarray(returns), np.asarray(lengths)),
            "success_rate": round(float(np.mean(success)), 4)}


BUILDERS = {"panda": PandaScenario.from_params}  # this module's scenarios (oodil.scenarios)
