"""The MuJoCo scenarios (§5.1): RL experts per source, 1000-step demonstrations from each.

``transferable`` follows the paper's definition: the demonstrations of the two sources whose
dynamics lie nearest the target's (Hopper: gravity 15 and 9.8 for a target of 12; Walker2d:
friction 24.8 and 9.9 for 19.9; HalfCheetah: (1, 0.9) and (0.9, 1) for (1, 1)), unless a source
states its own (``transferable: true|false``, e.g. from a replay, ``oodil.envs.replay``). A
``variant`` names a setting that is not the paper's: reports show ``<scenario>/<variant>`` and
put no paper figure beside it.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from oodil.config.settings import ExpertConfig, dataclass_from_section
from oodil.data.demos import Demonstrations
from oodil.envs.mujoco_dynamics import ENV_IDS, MujocoDynamics
from oodil.scenarios.base import EVAL_SEED, check_fraction, check_keys, demo_amount, find_source

if TYPE_CHECKING:
    from gymnasium.vector import VectorEnv

N_TRANSFERABLE = 2  # the paper: the two sources nearest the target's dynamics
DYNAMICS_KEY = {"hopper": "gravity", "walker2d": "foot_friction", "halfcheetah": "leg_force"}
# What a source's ``expert`` block may set: its seed and any ``experts`` setting but the
# evaluation, which every source shares.
EXPERT_KEYS = {"seed"} | set(ExpertConfig.__dataclass_fields__) - {"eval_episodes"}
# Observation sizes of the v5 envs without the x-position (one more with it).
OBS_DIM = {"hopper": 11, "walker2d": 17, "halfcheetah": 17}


@dataclass(frozen=True)
class MujocoSource:
    name: str
    dynamics: dict  # e.g. {"gravity": 9.8}
    demos: int  # trajectories to collect
    transferable: bool
    expert: tuple[tuple[str, Any], ...] = ()  # its own expert seed and settings (``expert``)

    def expert_settings(self, cfg: ExpertConfig, seed: int | None
                        ) -> tuple[ExpertConfig, int | None]:
        """The ``experts`` settings and seed this source's expert trains under: the run's,
        with what its ``expert`` block sets in their place."""
        own = dict(self.expert)
        return replace(cfg, **{k: v for k, v in own.items() if k != "seed"}), own.get("seed", seed)


def dynamics_vector(scenario: str, d: dict) -> np.ndarray:
    value = getattr(MujocoDynamics.from_dict(scenario, d), DYNAMICS_KEY[scenario])
    if value is None:
        raise ValueError(f"{scenario} dynamics need their parameter, got {d}")
    return np.atleast_1d(np.asarray(value, dtype=np.float64))


def _dynamics_only(d: dict) -> dict:
    return {k: v for k, v in d.items() if k in {*DYNAMICS_KEY.values(), "max_pitch"}}


def _own_expert(block: Any, where: str) -> tuple[tuple[str, Any], ...]:
    """A source's ``expert`` block, checked and typed: ``seed`` and ``experts`` settings."""
    if block is None:
        return ()
    check_keys(block, EXPERT_KEYS, where)
    settings = {k: v for k, v in block.items() if k != "seed"}
    typed = dataclass_from_section(ExpertConfig, where, settings)
    own = {k: getattr(typed, k) for k in settings}
    if "seed" in block:
        seed = block["seed"]
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"{where}.seed must be a whole number >= 0, got {seed!r}")
        own["seed"] = seed
    return tuple(sorted(own.items()))


@dataclass(frozen=True)
class MujocoTarget:
    """The target's MuJoCo environment (its dynamics), as a picklable recipe."""

    scenario: str
    dynamics: dict
    include_x: bool
    max_episode_steps: int

    def make(self, n: int) -> VectorEnv:
        from oodil.envs.mujoco_vector import MujocoVectorEnv

        return MujocoVectorEnv(n, self.scenario, self.dynamics, self.include_x,
                               self.max_episode_steps)


@dataclass(frozen=True)
class MujocoScenario:
    """Hopper, Walker2d or HalfCheetah: a target's dynamics and one RL expert per source."""

    scenario: str
    target: dict
    sources: tuple[MujocoSource, ...]
    demo_steps: int
    include_x: bool
    max_episode_steps: int = 1000
    variant: str | None = None  # a setting that is not the paper's (its conf file says which)

    @classmethod
    def from_params(cls, scenario: str, p: dict, fraction: float = 1.0) -> MujocoScenario:
        """From the scenario's block of params.yaml; ``fraction`` scales the demo counts."""
        if scenario not in ENV_IDS:
            raise ValueError(f"'{scenario}' is not a MuJoCo scenario")
        check_fraction(fraction)
        check_keys(p, {"target", "sources", "trajectories", "demo_steps", "include_x",
                       "max_episode_steps", "variant"}, scenario)
        target = _dynamics_only(dict(p["target"]))
        t_vec = dynamics_vector(scenario, target)
        items = list(p["sources"].items())
        counts = dict(p["trajectories"])
        if set(counts) != set(p["sources"]):
            raise ValueError(f"{scenario}.trajectories must name every source once: got "
                             f"{sorted(counts)}, sources {sorted(p['sources'])}")
        dist = []
        for name, s in items:
            check_keys(s, {DYNAMICS_KEY[scenario], "max_pitch", "transferable", "expert"},
                       f"{scenario}.sources.{name}")
            try:  # a bad value (a max_pitch <= 0, a missing parameter) names its source
                dist.append(float(np.linalg.norm(dynamics_vector(scenario, s) - t_vec)))
            except (TypeError, ValueError) as e:
                raise ValueError(f"{scenario}.sources.{name}: {e}") from None
        nearest = set(np.argsort(dist, kind="stable")[:N_TRANSFERABLE].tolist())
        sources = tuple(MujocoSource(name, _dynamics_only(dict(s)),
                                     demo_amount(counts[name], fraction,
                                                 f"{scenario}.trajectories.{name}", whole=True),
                                     bool(s["transferable"]) if s.get("transferable") is not None
                                     else i in nearest,
                                     _own_expert(s.get("expert"),
                                                 f"{scenario}.sources.{name}.expert"))
                        for i, (name, s) in enumerate(items))
        return cls(scenario, target, sources, int(p["demo_steps"]), bool(p["include_x"]),
                   int(p["max_episode_steps"]), p.get("variant"))

    @property
    def name(self) -> str:
        return self.scenario

    @property
    def obs_dim(self) -> int:
        return OBS_DIM[self.scenario] + int(self.include_x)

    def source(self, name: str) -> MujocoSource:
        return find_source(self.sources, name, self.scenario)

    def target_env(self, max_episode_steps: int | None = None) -> MujocoTarget:
        return MujocoTarget(self.scenario, dict(self.target), self.include_x,
                            self.max_episode_steps if max_episode_steps is None
                            else max_episode_steps)

    def composition(self) -> dict[str, float]:
        """Trajectories per source (before ``demos.fraction``)."""
        return {s.name: float(s.demos) for s in self.sources}

    def total_steps(self) -> int:
        return sum(s.demos * self.demo_steps for s in self.sources)

    def generate(self, seed: int, experts_dir: Path,
                 on_steps: Callable[[int], None] | None = None, min_length: int = 1
                 ) -> tuple[Demonstrations, dict]:
        """Roll every source's expert out, keeping episodes of at least ``min_length`` states
        (``rollout_demos``); the description holds each source's demo returns and how many
        episodes were rolled again."""
        from oodil.scenarios.experts import Expert, return_summary, rollout_demos

        parts, returns = [], {}
        next_id = 0
        for i, src in enumerate(self.sources):
            expert = Expert(Path(experts_dir) / src.name)
            part, ret, again = rollout_demos(expert, self.scenario, src.dynamics, src.demos,
                                             seed=seed * 100_000 + i * 10_000, source=src.name,
                                             steps=self.demo_steps, include_x=self.include_x,
                                             first_traj_id=next_id, on_steps=on_steps,
                                             min_length=min_length)
            part.transferable = np.full(part.n_trajectories, src.transferable)
            parts.append(part)
            next_id += part.n_trajectories
            returns[src.name] = {**return_summary(ret, part.lengths - 1),
                                 "short_episodes_rolled_again": again}
        demos = Demonstrations.concatenate(parts)
        demos.metadata.update({"oodil.scenario": self.scenario,
                               "oodil.env_id": ENV_IDS[self.scenario],
                               "oodil.include_x": str(self.include_x)})
        description = self.describe()
        for name, summary in returns.items():
            description["sources"][name]["demo_return"] = summary
        return demos, description

    def describe(self) -> dict:
        return {**({"variant": self.variant} if self.variant else {}), "target": self.target,
                "sources": {s.name: {**s.dynamics, "requested_trajectories": s.demos,
                                     "transferable": s.transferable} for s in self.sources}}

    expert_files = ("policy.zip", "vecnormalize.pkl")  # what train_demonstrator saves

    def demonstrator_record(self, name: str, cfg: ExpertConfig, seed: int | None) -> dict:
        """expert.json's description of source ``name``'s TRPO expert, without its
        evaluation: its dynamics, seed, steps and TRPO recipe (the source's ``expert`` block
        over ``cfg`` and ``seed``; a seed of None: none stated)."""
        source = self.source(name)
        cfg, seed = source.expert_settings(cfg, seed)
        return {"source": name, "kind": "trpo", **source.dynamics,
                **({} if seed is None else {"seed": seed}), "env_steps": cfg.steps,
                "trpo": cfg.recipe()}

    def train_demonstrator(self, name: str, cfg: ExpertConfig, seed: int, out: Path) -> dict:
        """TRPO on the source's own true reward, saved with its normaliser and evaluated on
        its own dynamics (under the source's ``expert`` block where it has one)."""
        from oodil.runtime.progress import step_printer
        from oodil.scenarios.experts import (
            SELECT_SEED,
            Expert,
            KeepBest,
            return_summary,
            rollout_demos,
            save_expert,
            train_expert,
        )

        source = self.source(name)
        record = self.demonstrator_record(name, cfg, seed)
        cfg, seed = source.expert_settings(cfg, seed)
        report = step_printer(f"experts {name}", cfg.steps, every=0.1)

        def episodes(folder: Path, n: int, first_seed: int) -> tuple[np.ndarray, np.ndarray]:
            demos, returns, _ = rollout_demos(Expert(folder), self.scenario, source.dynamics,
                                              n, first_seed, name, steps=self.max_episode_steps)
            return returns, demos.lengths - 1

        def judge(folder: Path) -> tuple[float, float]:
            returns, lengths = episodes(folder, cfg.keep_best_episodes, SELECT_SEED + seed)
            return float(np.mean(lengths >= self.max_episode_steps)), float(np.mean(returns))

        checkpoints = out / ".checkpoints"
        keep = (KeepBest(cfg.keep_best_every, checkpoints, judge) if cfg.keep_best_every
                else None)
        model, norm = train_expert(self.scenario, source.dynamics, cfg, seed,
                                   progress=lambda n: report(n, {}), callback=keep)
        if keep is None:
            save_expert(out, model, norm)
        else:
            keep.consider(int(model.num_timesteps))  # the last policy is a candidate too
            for file in self.expert_files:
                (checkpoints / "best" / file).replace(out / file)
            shutil.rmtree(checkpoints)
            record["kept"] = {"rule": "keep_best_every", "step": keep.kept_step,
                              "checkpoints": keep.table}
        returns, lengths = episodes(out, cfg.eval_episodes, EVAL_SEED + seed)
        return {**record, "evaluation": return_summary(returns, lengths)}

    def plot_demos(self, demos: Demonstrations, path: Path) -> None:
        """Each source's demonstration returns."""
        from oodil.scenarios.figures import plot_source_returns

        plot_source_returns(demos, path)

    def plot_weights(self, demos: Demonstrations, traj_weight: dict[str, np.ndarray],
                     path: Path) -> None:
        from oodil.scenarios.figures import plot_source_weights

        plot_source_weights(demos, traj_weight, path)


# this module's scenarios (oodil.scenarios)
BUILDERS = {name: partial(MujocoScenario.from_params, name) for name in ENV_IDS}
