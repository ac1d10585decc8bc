"""Any registered gymnasium env as the target (``scenario: gym``).

The target is an env id with its keyword arguments (``gym.target: {id: Pendulum-v1, kwargs:
{g: 10.0}}``); each source is the same id, or another with the same observation space, with
other arguments. A source's demonstrator is a stable-baselines3 or sb3-contrib algorithm
trained on that source's own reward by the experts stage (``expert: {algo: sac, steps: ...,
kwargs: {...}}``, rl-zoo-like defaults where ``kwargs`` is empty). Which sources the target can
reproduce is stated per source (``transferable``): a generic env has no replay rule to decide
it. Where the target and every source expose the same state setter (MuJoCo's ``set_state``,
classic control's ``unwrapped.state``; oodil.envs.gym_state), the pool records ``sim_state`` and
the reset-to-state baselines run; elsewhere it has none and they are refused by name.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode, SyncVectorEnv

from oodil.data.demos import Demonstrations
from oodil.envs.gym_state import get_sim_state, set_sim_state, sim_state_size
from oodil.runtime.model_files import load_sb3, save_sb3
from oodil.runtime.progress import silence_sb3
from oodil.scenarios.base import (
    EVAL_SEED,
    Rollouts,
    check_fraction,
    check_keys,
    demo_amount,
    falls_too_often,
    find_source,
)

if TYPE_CHECKING:
    from oodil.config.settings import ExpertConfig

BLOCK_KEYS = {"target", "sources", "trajectories", "max_episode_steps"}
SOURCE_KEYS = {"id", "kwargs", "transferable", "expert"}
EXPERT_KEYS = {"algo", "steps", "kwargs"}
MODEL_FILE = "model.zip"


def algorithm(name: str) -> Any:
    """The SB3 / sb3-contrib algorithm class called ``name`` (case-insensitive)."""
    import sb3_contrib
    import stable_baselines3
    from stable_baselines3.common.base_class import BaseAlgorithm

    known = {n.lower(): obj for m in (stable_baselines3, sb3_contrib) for n in m.__all__
             if isinstance(obj := getattr(m, n), type) and issubclass(obj, BaseAlgorithm)}
    if name.lower() not in known:
        raise ValueError(f"gym expert algo {name!r} is not an SB3 / sb3-contrib algorithm; "
                         f"choose one of {', '.join(sorted(known))}")
    return known[name.lower()]


@dataclass(frozen=True)
class EnvSpec:
    """A registered env id and its keyword arguments (as sorted pairs: the spec is hashable)."""

    id: str
    kwargs: tuple[tuple[str, Any], ...] = ()

    def make(self, max_episode_steps: int) -> gymnasium.Env:
        return gymnasium.make(self.id, max_episode_steps=max_episode_steps, **dict(self.kwargs))

    def to_dict(self) -> dict:
        return {"id": self.id, "kwargs": dict(self.kwargs)}

    def probe(self, where: str) -> tuple[gymnasium.Space, int | None]:
        """Made once: its observation space and its sim_state size (None: no state setter).
        An env that cannot be made (unknown id, kwargs it refuses) is refused by its
        setting's name."""
        try:
            env = gymnasium.make(self.id, **dict(self.kwargs))
        except Exception as exc:  # gymnasium's errors differ by cause and env
            raise ValueError(f"{where}: cannot make {self.id} with kwargs "
                             f"{dict(self.kwargs)}: {exc}") from exc
        try:
            return env.observation_space, sim_state_size(env)
        finally:
            env.close()


class StackedFinalObs(SyncVectorEnv):
    """gymnasium's SyncVectorEnv with same-step autoreset, its ``final_obs`` one float array
    (rows of the envs that ended; the others hold their current observation), as our own
    vector envs give it to the GAIL adapter."""

    def step(self, actions: np.ndarray) -> tuple:
        obs, reward, terminated, truncated, infos = super().step(actions)
        if "final_obs" in infos:
            stacked = np.array(obs, copy=True)
            for i in np.flatnonzero(infos["_final_obs"]):
                stacked[i] = infos["final_obs"][i]
            infos["final_obs"] = stacked
        return obs, reward, terminated, truncated, infos

    def sim_states(self) -> np.ndarray:
        """(num_envs, k) every env's sim_state (oodil.envs.gym_state): what ``reset_to``
        takes back."""
        return np.stack([get_sim_state(e) for e in self.envs])

    def reset_to(self, indices: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Put envs ``indices`` at stored sim_states (a new episode each); their observations."""
        states = np.asarray(states, dtype=np.float64).reshape(len(indices), -1)
        obs = []
        for j, i in enumerate(np.asarray(indices, dtype=np.int64)):
            self.envs[i].reset()
            obs.append(set_sim_state(self.envs[i], states[j]))
        return np.asarray(obs, dtype=np.float32)


@dataclass(frozen=True)
class GymTarget:
    """The target env, ``n`` copies with same-step autoreset (what the GAIL adapter reads)."""

    env: EnvSpec
    max_episode_steps: int

    def make(self, n: int) -> SyncVectorEnv:
        return StackedFinalObs([lambda: self.env.make(self.max_episode_steps)] * n,
                               autoreset_mode=AutoresetMode.SAME_STEP)


@dataclass(frozen=True)
class GymSource:
    name: str
    env: EnvSpec
    trajectories: int
    transferable: bool
    algo: str
    expert_steps: int
    expert_kwargs: tuple[tuple[str, Any], ...] = ()

    @property
    def dynamics(self) -> dict:
        return {**self.env.to_dict(), "transferable": self.transferable}


def _spec(d: dict, where: str, default_id: str | None = None) -> EnvSpec:
    env_id = d.get("id", default_id)
    if not env_id:
        raise ValueError(f"{where}.id must name a registered gymnasium env")
    kwargs = d.get("kwargs") or {}
    if not isinstance(kwargs, dict):
        raise ValueError(f"{where}.kwargs must be a mapping of keyword arguments")
    return EnvSpec(str(env_id), tuple(sorted(kwargs.items())))


@dataclass(frozen=True)
class GymScenario:
    """A gymnasium target and the sources of its pool, each with its own trained expert."""

    target: EnvSpec
    sources: tuple[GymSource, ...]
    max_episode_steps: int
    obs_dim: int
    sim_state_dim: int | None = None  # the target's, when every source's env has the same
    name: str = "gym"

    @classmethod
    def from_params(cls, p: dict, fraction: float = 1.0) -> GymScenario:
        """From the ``gym`` block of params.yaml; ``fraction`` scales every source's count."""
        check_fraction(fraction)
        check_keys(p, BLOCK_KEYS, "gym")
        target = _spec(p["target"], "gym.target")
        space, state_dim = target.probe("gym.target")
        if not isinstance(space, gymnasium.spaces.Box) or len(space.shape) != 1:
            raise ValueError(f"gym.target: {target.id}'s observations are {space}; the "
                             f"demonstrations contract needs a flat Box")
        counts = dict(p["trajectories"])
        if set(counts) != set(p["sources"]):
            raise ValueError(f"gym.trajectories must name every source once: got "
                             f"{sorted(counts)}, sources {sorted(p['sources'])}")
        sources = []
        for name, s in p["sources"].items():
            where = f"gym.sources.{name}"
            check_keys(s, SOURCE_KEYS, where)
            expert = s.get("expert") or {}
            check_keys(expert, EXPERT_KEYS, f"{where}.expert")
            if not isinstance(s.get("transferable"), bool):
                raise ValueError(f"{where}.transferable must be true or false: the ground "
                                 f"truth a generic env cannot decide")
            spec = _spec(s, where, target.id)
            theirs, their_state_dim = spec.probe(where)
            if their_state_dim != state_dim:
                state_dim = None  # no common state to reset the target to
            if not isinstance(theirs, gymnasium.spaces.Box) or theirs.shape != space.shape:
                raise ValueError(f"{where}: {spec.id}'s observations are {theirs}, not of the "
                                 f"target's shape {space.shape}: its states cannot be "
                                 f"imitated by the target")
            sources.append(GymSource(
                name, spec,
                demo_amount(counts[name], fraction, f"gym.trajectories.{name}", whole=True),
                s["transferable"],
                str(expert.get("algo", "sac")), int(expert.get("steps", 20_000)),
                tuple(sorted((expert.get("kwargs") or {}).items()))))
        return cls(target, tuple(sources), int(p["max_episode_steps"]), int(space.shape[0]),
                   state_dim)

    def source(self, name: str) -> GymSource:
        return find_source(self.sources, name, "gym")

    def target_env(self, max_episode_steps: int | None = None) -> GymTarget:
        return GymTarget(self.target, self.max_episode_steps if max_episode_steps is None
                         else max_episode_steps)

    def composition(self) -> dict[str, float]:
        """Trajectories per source (before ``demos.fraction``)."""
        return {s.name: float(s.trajectories) for s in self.sources}

    def total_steps(self) -> int:
        return sum(s.trajectories * self.max_episode_steps for s in self.sources)

    def describe(self) -> dict:
        return {"target": self.target.to_dict(),
                "sources": {s.name: {**s.dynamics, "requested_trajectories": s.trajectories}
                            for s in self.sources}}

    expert_files = (MODEL_FILE,)  # what train_demonstrator saves

    def demonstrator_record(self, name: str, cfg: ExpertConfig, seed: int | None) -> dict:
        """expert.json's description of source ``name``'s expert, without its evaluation
        (``seed`` None: no seed stated)."""
        source = self.source(name)
        return {"source": name, "kind": source.algo, **source.dynamics,
                **({} if seed is None else {"seed": seed}), "env_steps": source.expert_steps}

    def train_demonstrator(self, name: str, cfg: ExpertConfig, seed: int, out: Path) -> dict:
        """The source's algorithm on its own reward (``cfg``, TRPO's settings, is not read),
        saved as ``model.zip`` and evaluated on its own env."""
        source = self.source(name)
        record = self.demonstrator_record(name, cfg, seed)
        with closing(source.env.make(self.max_episode_steps)) as env:
            model = algorithm(source.algo)("MlpPolicy", env, seed=seed, verbose=0,
                                           device="cpu", **dict(source.expert_kwargs))
            silence_sb3(model)  # no SB3 log folder left in the temp directory
            model.learn(total_timesteps=source.expert_steps)
        save_sb3(model, out / MODEL_FILE)
        part, returns, _ = self._rollouts(source, model, cfg.eval_episodes, EVAL_SEED + seed,
                                          0)
        from oodil.scenarios.experts import return_summary

        return {**record, "evaluation": return_summary(returns, part.lengths - 1)}

    def _rollouts(self, source: GymSource, model: Any, episodes: int, seed: int,
                  first_traj_id: int, on_steps: Callable[[int], None] | None = None,
                  min_length: int = 1) -> Rollouts:
        """``episodes`` deterministic episodes of ``model`` on the source's env: the first of
        seeds ``seed``, ``seed + 1``, ... to last ``min_length`` states (the others are rolled
        again, and counted); the demonstrations and each episode's return."""
        env = source.env.make(self.max_episode_steps)
        with_state = self.sim_state_dim is not None
        obs_parts, act_parts, rew_parts, sim_parts, returns = [], [], [], [], []
        rolled_again, ep = 0, -1
        try:
            while len(returns) < episodes:
                ep += 1
                obs, _ = env.reset(seed=seed + ep)
                states, actions, rewards = [obs], [], []
                sims = [get_sim_state(env)] if with_state else []
                done = False
                while not done:
                    action, _ = model.predict(obs, deterministic=True)
                    obs, reward, terminated, truncated, _ = env.step(action)
                    states.append(obs)
                    if with_state:
                        sims.append(get_sim_state(env))
                    actions.append(np.asarray(action, dtype=np.float32).reshape(-1))
                    rewards.append(float(reward))
                    done = terminated or truncated
                if len(states) < min_length:
                    rolled_again += 1
                    if rolled_again > episodes:
                        raise falls_too_often(source.name, rolled_again, len(returns),
                                              episodes, min_length)
                    continue
                obs_parts.append(np.asarray(states, dtype=np.float32))
                act_parts.append(np.vstack([actions, np.full((1, len(actions[0])), np.nan)]))
                rew_parts.append(np.append(rewards, np.nan))
                sim_parts.extend([np.asarray(sims)] if with_state else [])
                returns.append(sum(rewards))
                if on_steps is not None:
                    on_steps(len(actions))
        finally:
            env.close()
        lengths = np.array([len(o) for o in obs_parts], dtype=np.int64)
        demos = Demonstrations(
            traj_id=np.arange(first_traj_id, first_traj_id + episodes, dtype=np.int64),
            offsets=np.concatenate([[0], np.cumsum(lengths)]),
            obs=np.concatenate(obs_parts), source=np.full(episodes, source.name, dtype=object),
            transferable=np.full(episodes, source.transferable),
            sim_state=np.concatenate(sim_parts) if with_state else None,
            action=np.concatenate(act_parts).astype(np.float32),
            reward=np.concatenate(rew_parts).astype(np.float32))
        return Rollouts(demos, np.asarray(returns), rolled_again)

    def generate(self, seed: int, experts_dir: Path,
                 on_steps: Callable[[int], None] | None = None, min_length: int = 1
                 ) -> tuple[Demonstrations, dict]:
        """Every source's expert rolled out deterministically from seeds of its own, keeping
        episodes of at least ``min_length`` states; the description holds each source's demo
        returns and how many episodes were rolled again."""
        from oodil.scenarios.experts import return_summary

        parts, description, next_id = [], self.describe(), 0
        for i, src in enumerate(self.sources):
            path = Path(experts_dir) / src.name / MODEL_FILE
            if not path.exists():
                raise FileNotFoundError(f"no {path}: run `dvc repro experts@{src.name}` first")
            model = load_sb3(algorithm(src.algo), path)
            part, returns, again = self._rollouts(src, model, src.trajectories,
                                                  seed * 100_000 + i * 10_000, next_id,
                                                  on_steps, min_length)
            parts.append(part)
            next_id += part.n_trajectories
            description["sources"][src.name]["demo_return"] = {
                **return_summary(returns, part.lengths - 1),
                "short_episodes_rolled_again": again}
        demos = Demonstrations.concatenate(parts)
        demos.metadata.update({"oodil.scenario": "gym", "oodil.env_id": self.target.id})
        return demos, description

    def plot_demos(self, demos: Demonstrations, path: Path) -> None:
        """Each source's demonstration returns."""
        from oodil.scenarios.figures import plot_source_returns

        plot_source_returns(demos, path)

    def plot_weights(self, demos: Demonstrations, traj_weight: dict[str, np.ndarray],
                     path: Path) -> None:
        from oodil.scenarios.figures import plot_source_weights

        plot_source_weights(demos, traj_weight, path)


BUILDERS = {"gym": GymScenario.from_params}  # this module's scenarios (oodil.scenarios)
