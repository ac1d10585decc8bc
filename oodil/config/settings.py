"""params.yaml as typed, frozen settings: one section per block, checked as a whole before a
stage writes anything. An unknown or mistyped key is refused with its dotted name and the keys
its block takes. The scenario's own block is read by its `Scenario` (``oodil.scenarios``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, TypeVar

import yaml

from oodil.data.limits import read_yaml_file

T = TypeVar("T")
TERMINAL_MODES = ("end", "bootstrap", "absorbing")
STANDARDISE_BY = ("all", "weighted")  # gail/dac.discriminator.standardise_by (data/standardise.py)
REWARD_FORMS = ("positive", "logit")  # the policy's reward read from D (discriminator.py)
EXECUTOR_KINDS = ("local", "ray")
# transfer.score: how D_k becomes a weight (oodil/weighting/transferability.py)
TRANSFER_SCORES = ("transition", "trajectory_logit", "trajectory", "trajectory_mean")
TRANSFER_STARTS = ("target", "own")  # transfer.starts: where each cluster's GAIL episodes begin
TRANSFER_SCALINGS = ("cluster", "pool")  # transfer.scaling: whose statistics scale D_k's input
# the top-level keys of params.yaml besides the active scenario's block
BLOCKS = ("seed", "methods", "n_workers", "executor", "demos", "experts", "cluster", "gail",
          "dac", "transfer", "baselines", "imitate", "evaluate", "finetune", "scenario",
          "source_names")


class ParamsError(ValueError):
    """params.yaml is missing, unreadable or lacks a setting."""


def load_params(path: str | os.PathLike = "params.yaml") -> dict:
    path = Path(path)
    if not path.exists():
        raise ParamsError(f"no {path} here: run the stage from the repository root")
    try:
        params = read_yaml_file(path)
    except yaml.YAMLError as exc:
        raise ParamsError(f"{path} is not valid YAML: {exc}") from exc
    if not isinstance(params, dict):
        raise ParamsError(f"{path} must hold a mapping of settings")
    return params


def dataclass_from_section(cls: type[T], section: str, values: Any) -> T:
    """Build a settings dataclass from one params.yaml block, refusing unknown keys by their
    dotted names (lists become tuples: the sections are frozen)."""
    if not isinstance(values, dict):
        raise ParamsError(f"params '{section}' must be a mapping of settings")
    known = [f.name for f in fields(cls)]
    unknown = sorted(set(values) - set(known))
    if unknown:
        names = ", ".join(f"{section}.{k}" for k in unknown)
        raise ParamsError(f"unknown {section} settings: {names}; {section} takes: "
                          f"{', '.join(known)}")
    types = {f.name: str(f.type) for f in fields(cls)}
    return cls(**{k: _typed(v, types[k], f"{section}.{k}") for k, v in values.items()})


def _typed(value: Any, annotation: str, name: str) -> Any:
    """``value`` as the field's type: int (a whole float such as 2e5 is taken), float (an int is
    taken), bool, str, a tuple of ints; ``| None`` allows null. Anything else is refused with
    the setting's dotted name."""
    kinds = [a.strip() for a in annotation.split("|")]
    if value is None and "None" in kinds:
        return None
    kind = kinds[0]
    if kind == "int" and isinstance(value, int) and not isinstance(value, bool):
        return value
    if kind == "int" and isinstance(value, float) and value.is_integer():
        return int(value)
    if kind == "float" and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if kind == "bool" and isinstance(value, bool):
        return value
    if kind == "str" and isinstance(value, str):
        return value
    if kind == "dict" and isinstance(value, dict):
        return value
    if kind.startswith("tuple") and isinstance(value, (list, tuple)):
        items = tuple(value)
        if all(isinstance(i, int) and not isinstance(i, bool) for i in items):
            return items
    raise ParamsError(f"{name} must be {annotation.replace(' | None', ' or null')}, "
                      f"got {value!r}")


class ExecutorError(RuntimeError):
    """The executor cannot run (Ray missing, a bad setting)."""


@dataclass(frozen=True)
class Executor:
    """Where jobs run (``executor`` and ``n_workers`` in params.yaml)."""

    kind: str = "local"
    n_workers: int = 1  # local: processes; ray without an address: CPUs of the local Ray
    address: str | None = None  # ray: an existing cluster ("auto", "ray://head:10001")
    cpus_per_job: float = 1.0  # ray: CPUs each task reserves (and torch threads it uses)
    share_cores: bool = False  # n_workers "auto": a short last round runs beside the others

    def __post_init__(self) -> None:
        if self.kind not in EXECUTOR_KINDS:
            raise ValueError(f"executor.kind must be one of {', '.join(EXECUTOR_KINDS)}, got "
                             f"{self.kind!r}")
        if self.n_workers < 1 or self.cpus_per_job <= 0:
            raise ValueError("n_workers must be >= 1 and executor.cpus_per_job > 0")
        if self.kind == "ray" and self.address is None and self.cpus_per_job > self.n_workers:
            cpus = "1 CPU" if self.n_workers == 1 else f"{self.n_workers} CPUs"
            raise ValueError(f"a local Ray with {cpus} cannot start a job that reserves "
                             f"{self.cpus_per_job:g} CPUs: set n_workers (--workers) to at "
                             f"least {math.ceil(self.cpus_per_job)} or lower "
                             f"executor.cpus_per_job")

    @classmethod
    def from_params(cls, params: dict) -> Executor:
        ex = params.get("executor") or {}
        if not isinstance(ex, dict):
            raise ValueError("params 'executor' must be a mapping (kind, address, cpus_per_job)")
        unknown = set(ex) - {"kind", "address", "cpus_per_job"}
        if unknown:
            raise ValueError(f"unknown executor setting(s): {', '.join(sorted(unknown))}")
        workers = params.get("n_workers", "auto")
        return cls(kind=str(ex.get("kind", "local")), n_workers=resolve_workers(workers),
                   address=ex.get("address") or None,
                   cpus_per_job=float(ex.get("cpus_per_job", 1.0)),
                   share_cores=workers in (None, "auto"))

    def processes(self, n_jobs: int) -> int:
        """Local processes for ``n_jobs`` jobs: one per worker, except that with
        ``share_cores`` every job starts at once when they outnumber the workers by at most
        half the workers, so a last round of fewer jobs than cores leaves none idle (three
        final GAILs on two cores: docs/benchmarks.md#driving-the-default-run-one-replicate)."""
        if self.share_cores and n_jobs <= self.n_workers + self.n_workers // 2:
            return n_jobs
        return min(self.n_workers, n_jobs)

    def describe(self) -> str:
        if self.kind == "local":
            return f"{self.n_workers} local worker{'s' * (self.n_workers > 1)}"
        where = self.address or f"a local Ray with {self.n_workers} CPUs"
        return f"Ray ({where}, {self.cpus_per_job:g} CPU per job)"


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
               else os.cpu_count() or 1)


def resolve_workers(value: Any) -> int:
    """``n_workers`` from params: an int, or "auto" for every core this process may use."""
    if value in (None, "auto"):
        return default_workers()
    n = int(value)
    if n < 1:
        raise ValueError(f"n_workers must be >= 1 or 'auto', got {value}")
    return n


def require_at_least_one(section: str, settings: object, *names: str) -> None:
    """Refuse any of ``names`` below 1, by its dotted name."""
    for name in names:
        if getattr(settings, name) < 1:
            raise ValueError(f"{section}.{name} must be >= 1, got {getattr(settings, name)}")


CLUSTER_METHODS = ("contrastive", "kmeans", "none")
CENTRE_INITS = ("kmeans++", "random")
BATCH_SAMPLINGS = ("length", "uniform")


@dataclass(frozen=True)
class ClusterConfig:
    """The cluster stage (``cluster``); defaults are the paper's."""

    method: str = "contrastive"  # contrastive (paper), kmeans (Appendix C.6), none (one cluster)
    n_clusters: int = 10  # K: Driving 10, MuJoCo 5, Panda 10 (paper)
    sub_length: int = 15  # states per sub-trajectory: Driving 15, MuJoCo and Panda 20
    stride: int = 1  # rows between the states of a sub-trajectory (1 = contiguous)
    hidden: int = 128  # LSTM hidden size (paper)
    batch_size: int = 128  # trajectories per batch, two sub-trajectories each (paper)
    lr: float = 0.01  # Adam (paper)
    lam: float = 0.01  # λ, weight of the clustering term (paper)
    temperature: float = 0.5  # divides the cosine similarities of Eq. 1 (paper: 1, plain cosine)
    pretrain_iters: int = 200  # contrastive-only iterations before the centres exist (paper)
    joint_iters: int = 2000  # iterations of the joint loss (paper)
    batch_sampling: str = "length"  # length (each state counts once) or uniform (per trajectory)
    init_max_windows: int = 5000  # sub-trajectories whose representations seed the centres
    centre_init: str = "kmeans++"  # kmeans++, or random (paper: K random trajectories)
    kmeans_max_windows: int = 20000  # sub-trajectories given to k-means (kmeans method)
    far_quantile: float = 0.99  # training distances below this quantile count as "near"

    def __post_init__(self) -> None:
        if self.method not in CLUSTER_METHODS:
            raise ValueError(f"cluster.method must be one of {CLUSTER_METHODS}, "
                             f"got '{self.method}'")
        if self.centre_init not in CENTRE_INITS:
            raise ValueError(f"cluster.centre_init must be one of {CENTRE_INITS}, "
                             f"got '{self.centre_init}'")
        if self.batch_sampling not in BATCH_SAMPLINGS:
            raise ValueError(f"cluster.batch_sampling must be one of {BATCH_SAMPLINGS}, "
                             f"got '{self.batch_sampling}'")
        require_at_least_one("cluster", self, "n_clusters", "sub_length", "stride", "hidden",
                             "batch_size")
        if self.sub_length < 2:
            raise ValueError(f"cluster.sub_length must be >= 2 (a sub-trajectory needs one "
                             f"transition), got {self.sub_length}")
        if self.temperature <= 0:
            raise ValueError(f"cluster.temperature must be > 0, got {self.temperature}")

    @classmethod
    def from_params(cls, p: dict) -> ClusterConfig:
        return dataclass_from_section(cls, "cluster", p)

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class BaselineConfig:
    """The feasibility baselines (``baselines``)."""

    gamma: float = 0.99  # discount of the tracking distance along a demonstration
    fail_distance: float = 3.0  # distance (std units) charged per step after an early end
    id_rollout_steps: int = 100_000  # imitator transitions that train g(s, s' - s) -> a
    id_calibration_steps: int = 50_000  # a separate rollout whose episodes calibrate scores
    id_calibration_episodes: int = 200  # at most this many of those episodes
    id_n_envs: int = 64
    id_hidden: tuple[int, ...] = (256, 256)
    id_epochs: int = 20
    id_batch_size: int = 256
    id_learning_rate: float = 1e-3
    fmdp_steps: int = 300_000  # PPO steps of the tracking policy, per demonstrator group

    def __post_init__(self) -> None:
        if not 0 < self.gamma <= 1:
            raise ValueError(f"baselines.gamma must be in (0, 1], got {self.gamma}")

    @classmethod
    def from_params(cls, p: dict) -> BaselineConfig:
        return dataclass_from_section(cls, "baselines", p)


@dataclass(frozen=True)
class GAILConfig:
    """PPO and discriminator settings (``gail`` in params.yaml)."""

    n_envs: int = 32
    n_steps: int = 128  # per env and rollout: a rollout is n_envs * n_steps transitions
    batch_size: int = 1024
    n_epochs: int = 5
    learning_rate: float = 3e-4
    anneal_lr: bool = True  # PPO's learning rate falls linearly to 0 (a stable end point)
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    log_std_init: float = -1.0  # initial log standard deviation of the Gaussian policy
    policy_hidden: tuple[int, ...] = (64, 64)
    disc_hidden: tuple[int, ...] = (64, 64)
    disc_lr: float = 1e-3
    disc_updates: int = 16  # discriminator gradient steps per rollout
    disc_batch: int = 1024  # demonstration and policy transitions per discriminator step
    disc_grad_penalty: float = 0.0  # weight of the gradient penalty (DAC: 10); 0 = none
    normalise_reward: bool = True  # PPO sees returns scaled by their running std (VecNormalize)
    normalise_obs: bool = False  # the policy sees states standardised by the demos' statistics
    standardise_by: str = "all"  # the statistics D's input (and, with normalise_obs, the
    # policy's) are standardised by: all: every demonstration transition alike; weighted: the
    # demonstrations as drawn ∝ weight (a transition of weight 0 counts for nothing)
    reward: str = "positive"  # positive: -log D (>= 0); logit: log(1 - D) - log D
    reward_clip: float = 10.0  # rewards are clipped to [-reward_clip, reward_clip]
    terminal: str = "end"  # end: a terminated episode's return stops there; bootstrap: every
    # end is treated as a time limit (see ImitationVecEnv), for tasks that end at their goal;
    # absorbing: an absorbing state after each end, remembering the end state (after DAC),
    # whose reward the discriminator learns from the demonstrations that terminated

    def __post_init__(self) -> None:
        check_choice("gail.terminal", self.terminal, TERMINAL_MODES)
        check_choice("gail.reward", self.reward, REWARD_FORMS)
        check_choice("gail.standardise_by", self.standardise_by, STANDARDISE_BY)

    @property
    def discriminator(self) -> DiscriminatorConfig:
        """The discriminator's settings among these (``disc_*``, reward, clip, terminal)."""
        return DiscriminatorConfig(hidden=self.disc_hidden, lr=self.disc_lr,
                                   updates=self.disc_updates, batch=self.disc_batch,
                                   grad_penalty=self.disc_grad_penalty, reward=self.reward,
                                   reward_clip=self.reward_clip, terminal=self.terminal,
                                   standardise_by=self.standardise_by)

    @classmethod
    def from_params(cls, p: dict, overrides: dict | None = None,
                    where: str = "gail") -> GAILConfig:
        """The ``gail`` block, with a stage's own ``overrides`` (``transfer.gail``) on top."""
        if overrides is not None and not isinstance(overrides, dict):
            raise ParamsError(f"params '{where}' must be a mapping of gail settings")
        return dataclass_from_section(cls, where, {**p, **(overrides or {})})

    @classmethod
    def for_transfer(cls, params: dict) -> GAILConfig:
        """The per-cluster GAILs' settings: ``gail`` with ``transfer.gail`` on top."""
        return cls.from_params(params["gail"], params["transfer"].get("gail"), "transfer.gail")


@dataclass(frozen=True)
class DiscriminatorConfig:
    """The state-only discriminator D(s, s') and the reward read from it, whichever generator
    learns from it (``dac.discriminator``; PPO-GAIL's are its ``gail.disc_*`` settings).
    ``updates``: gradient steps per rollout (PPO-GAIL) or per vector step (DAC)."""

    hidden: tuple[int, ...] = (256, 256)
    lr: float = 3e-4
    updates: int = 1
    batch: int = 256  # demonstration and policy transitions per step
    grad_penalty: float = 10.0  # weight of the gradient penalty (DAC: 10); 0 = none
    reward: str = "logit"  # positive: -log D (>= 0); logit: log(1 - D) - log D
    reward_clip: float = 10.0
    terminal: str = "absorbing"  # end | bootstrap | absorbing (``gail.terminal``)
    standardise_by: str = "all"  # all | weighted (``gail.standardise_by``); with
    # dac.generator.normalise_obs the generator's input follows it too

    def __post_init__(self) -> None:
        check_choice("dac.discriminator.terminal", self.terminal, TERMINAL_MODES)
        check_choice("dac.discriminator.standardise_by", self.standardise_by, STANDARDISE_BY)
        check_choice("dac.discriminator.reward", self.reward, REWARD_FORMS)
        require_at_least_one("dac.discriminator", self, "updates", "batch")


@dataclass(frozen=True)
class SACConfig:
    """DAC's generator: SB3 SAC (``dac.generator``). Every vector step of ``n_envs`` copies is
    followed by ``gradient_steps`` updates: update-to-data ratio gradient_steps / n_envs."""

    n_envs: int = 4
    gradient_steps: int = 1
    batch_size: int = 256
    buffer_size: int = 1_000_000
    learning_starts: int = 10_000  # env steps of random actions before the first update
    learning_rate: float = 3e-4
    gamma: float = 0.99
    tau: float = 0.005
    ent_coef: str = "auto"  # SAC's entropy weight: auto (learned), auto_<init> or a number
    policy_hidden: tuple[int, ...] = (256, 256)
    normalise_obs: bool = True  # actor and critics see states standardised by the demos'

    def __post_init__(self) -> None:
        require_at_least_one("dac.generator", self, "n_envs", "gradient_steps", "batch_size",
                             "buffer_size")
        if not 0 < self.gamma < 1:
            raise ValueError(f"dac.generator.gamma must be in (0, 1), got {self.gamma}")


@dataclass(frozen=True)
class DACConfig:
    """The off-policy imitator (``dac``: its ``generator`` and ``discriminator`` blocks)."""

    generator: SACConfig = field(default_factory=SACConfig)
    discriminator: DiscriminatorConfig = field(default_factory=DiscriminatorConfig)

    @property
    def n_envs(self) -> int:
        return self.generator.n_envs

    @property
    def gamma(self) -> float:
        return self.generator.gamma

    @classmethod
    def from_params(cls, p: Any) -> DACConfig:
        if not isinstance(p, dict):
            raise ParamsError("params 'dac' must be a mapping with generator and discriminator")
        unknown = sorted(set(p) - {"generator", "discriminator"})
        if unknown:
            raise ParamsError(f"unknown dac settings: {', '.join(f'dac.{k}' for k in unknown)};"
                              f" dac takes: generator, discriminator")
        return cls(dataclass_from_section(SACConfig, "dac.generator", p.get("generator", {})),
                   dataclass_from_section(DiscriminatorConfig, "dac.discriminator",
                                          p.get("discriminator", {})))


def dotted(value: Any, prefix: str = "") -> dict[str, Any]:
    """Nested dicts as one dict of dotted keys (``gail.n_envs``), under ``prefix`` if given."""
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(dotted(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: value}


@dataclass(frozen=True)
class ExpertConfig:
    """TRPO settings, rl-zoo's for Hopper (``experts`` in params.yaml)."""

    steps: int = 1_000_000
    n_envs: int = 2
    n_steps: int = 1024  # per env and rollout
    batch_size: int = 128  # critic minibatch
    learning_rate: float = 1e-3  # critic
    gamma: float = 0.99
    gae_lambda: float = 0.95
    cg_max_steps: int = 25
    cg_damping: float = 0.1
    n_critic_updates: int = 20
    target_kl: float = 0.01
    policy_hidden: tuple[int, ...] = (64, 64)
    eval_episodes: int = 10  # deterministic episodes on the source's own dynamics
    keep_best_every: int = 0  # > 0: every this many steps a checkpoint is judged on the
    # source's own dynamics and the best kept (most episodes to the time limit, then return);
    # 0: the policy at the end of training
    keep_best_episodes: int = 10  # judging episodes per checkpoint (with keep_best_every)

    def __post_init__(self) -> None:
        if self.keep_best_every < 0:
            raise ValueError(f"experts.keep_best_every must be >= 0, got {self.keep_best_every}")
        if self.keep_best_episodes < 1:
            raise ValueError("experts.keep_best_episodes must be >= 1, got "
                             f"{self.keep_best_episodes}")

    @classmethod
    def from_params(cls, p: dict) -> ExpertConfig:
        return dataclass_from_section(cls, "experts", p)

    def recipe(self) -> dict:
        """The settings that shape a trained expert besides its steps (not its evaluation);
        the checkpoint rule (``keep_best_every``, ``keep_best_episodes``) only where it is on
        (the experts trained before it keep theirs)."""
        rule = ("keep_best_every", "keep_best_episodes")
        return {f.name: getattr(self, f.name) for f in fields(self)
                if f.name not in ("steps", "eval_episodes")
                and not (f.name in rule and self.keep_best_every == 0)}


@dataclass(frozen=True)
class DemosSettings:
    """Where the pool comes from (``demos``): the user's file (``path``), else the scenario's
    demonstrators, every source's amount scaled by ``fraction``."""

    path: str | None = None
    fraction: float = 0.04

    def __post_init__(self) -> None:
        if not 0 < self.fraction <= 1:
            raise ValueError(f"demos.fraction must be in (0, 1], got {self.fraction}")


@dataclass(frozen=True)
class TransferSettings:
    """The per-cluster GAILs (``transfer``): env steps per cluster, how D becomes a weight
    (``score``, ``oodil.weighting.transferability``), where their episodes start (``starts``: the
    target's own start states, or those of the cluster's demonstrations where they carry
    ``sim_state``), whose statistics standardise D_k's input (``scaling``: the cluster's, or
    the whole pool's, one for every cluster), and GAIL settings of their own on top of
    ``gail`` (``gail``)."""

    steps: int = 600_000
    algorithm: str = "ppo_gail"  # the imitator of the per-cluster runs (oodil/imitators/)
    score: str = "transition"
    starts: str = "target"
    scaling: str = "cluster"
    select: str = "last"  # which D_k is read: the last, or the least distinguishable's
    checkpoint_every: int = 0
    holdout: float = 0.1
    gail: dict | None = field(default_factory=dict)

    def __post_init__(self) -> None:
        require_at_least_one("transfer", self, "steps")
        check_transfer_score(self.score)
        check_choice("transfer.starts", self.starts, TRANSFER_STARTS)
        check_choice("transfer.scaling", self.scaling, TRANSFER_SCALINGS)
        check_selection("transfer", self.select, self.checkpoint_every, self.holdout)


SELECT_RULES = ("last", "least_distinguishable", "closest_length",  # adversarial/selection.py
                "closest_states", "closest_ends")


@dataclass(frozen=True)
class ImitateSettings:
    """The final GAIL (``imitate``): env steps per method and seed, its seeds, the evaluations
    of its learning curve (every ``eval_every`` steps; 0 = at the end only), and which policy
    is kept (``select``: the last, or the checkpoint every ``checkpoint_every`` steps least
    distinguishable from the held-out share ``holdout`` of the demonstrations)."""

    steps: int = 1_500_000
    algorithm: str = "ppo_gail"  # the final imitator (oodil/imitators/): ppo_gail | dac
    seeds: tuple[int, ...] = (0,)
    eval_every: int = 150_000
    eval_episodes: int = 30
    eval_seed: int = 5000
    select: str = "last"
    checkpoint_every: int = 0
    holdout: float = 0.1

    def __post_init__(self) -> None:
        require_at_least_one("imitate", self, "steps")
        if not self.seeds:
            raise ValueError("imitate.seeds lists no seed")
        if self.eval_every < 0 or self.eval_episodes < 1:
            raise ValueError("imitate.eval_every must be >= 0 and imitate.eval_episodes >= 1")
        check_selection("imitate", self.select, self.checkpoint_every, self.holdout)


@dataclass(frozen=True)
class EvaluateSettings:
    """The evaluate stage (``evaluate``): episodes per policy, from seed ``seed`` on."""

    episodes: int = 100
    seed: int = 10_000

    def __post_init__(self) -> None:
        require_at_least_one("evaluate", self, "episodes")


@dataclass(frozen=True)
class FinetuneSettings:
    """The finetune stage (``finetune``): extra demonstrations (``path``; none = nothing to
    do), the method whose models score them, the fine-tuning steps per seed, and whether far
    trajectories get new clusters first (``adapt``, at most ``new_clusters``)."""

    path: str | None = None
    method: str = "ours"
    steps: int = 300_000
    adapt: bool = False
    new_clusters: int = 2

    def __post_init__(self) -> None:
        require_at_least_one("finetune", self, "steps", "new_clusters")


@dataclass(frozen=True)
class Settings:
    """Every block of params.yaml but the scenario's, typed; ``params`` is the whole mapping
    (the scenario's block is the `Scenario`'s to read)."""

    seed: int
    methods: tuple[str, ...]
    executor: Executor
    demos: DemosSettings
    experts: ExpertConfig
    cluster: ClusterConfig
    gail: GAILConfig
    transfer_gail: GAILConfig  # ``gail`` with ``transfer.gail`` on top
    dac: DACConfig
    transfer: TransferSettings
    baselines: BaselineConfig
    imitate: ImitateSettings
    evaluate: EvaluateSettings
    finetune: FinetuneSettings
    scenario: str
    params: dict

    @classmethod
    def from_params(cls, params: dict) -> Settings:
        """Check every block; the first unknown key, bad value or missing block is refused."""
        scenario = _block(params, "scenario")
        if not isinstance(scenario, str):
            raise ParamsError(f"params 'scenario' must name a scenario, got {scenario!r}")
        unknown = sorted(set(params) - set(BLOCKS) - {scenario})
        if unknown:
            raise ParamsError(f"unknown setting(s) {', '.join(unknown)} at the top of "
                              f"params.yaml; it takes {', '.join(BLOCKS)} and the scenario's "
                              f"block ({scenario})")
        _block(params, scenario)
        methods = _block(params, "methods")
        if not isinstance(methods, list) or not all(isinstance(m, str) for m in methods):
            raise ParamsError("params 'methods' must be a list of method names")
        if not methods:
            raise ParamsError("params 'methods' lists no method")
        if len(set(methods)) < len(methods):
            raise ParamsError(f"params 'methods' names a method twice: {methods}")
        transfer = dataclass_from_section(TransferSettings, "transfer",
                                          _block(params, "transfer"))
        return cls(
            seed=_typed(_block(params, "seed"), "int", "seed"),
            methods=tuple(methods),
            executor=Executor.from_params(params),
            demos=dataclass_from_section(DemosSettings, "demos", _block(params, "demos")),
            experts=ExpertConfig.from_params(_block(params, "experts")),
            cluster=ClusterConfig.from_params(_block(params, "cluster")),
            gail=GAILConfig.from_params(_block(params, "gail")),
            transfer_gail=GAILConfig.for_transfer(params),
            dac=DACConfig.from_params(_block(params, "dac")),
            transfer=transfer,
            baselines=BaselineConfig.from_params(_block(params, "baselines")),
            imitate=dataclass_from_section(ImitateSettings, "imitate", _block(params, "imitate")),
            evaluate=dataclass_from_section(EvaluateSettings, "evaluate",
                                            _block(params, "evaluate")),
            finetune=dataclass_from_section(FinetuneSettings, "finetune",
                                            _block(params, "finetune")),
            scenario=scenario,
            params=params)


def check_choice(name: str, value: str, choices: tuple[str, ...]) -> str:
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}, got {value!r}")
    return value


def check_selection(block: str, select: str, checkpoint_every: int, holdout: float) -> None:
    """``<block>.select`` (adversarial/selection.py) with its checkpoints and holdout."""
    check_choice(f"{block}.select", select, SELECT_RULES)
    if select != "last" and checkpoint_every < 1:
        raise ValueError(f"{block}.checkpoint_every must be >= 1 with {block}.select {select}")
    if not 0 < holdout <= 0.5:
        raise ValueError(f"{block}.holdout must be in (0, 0.5], not {holdout}")


def check_transfer_score(score: str) -> str:
    return check_choice("transfer.score", score, TRANSFER_SCORES)


def _block(params: dict, name: str) -> Any:
    if name not in params:
        raise ParamsError(f"params.yaml lacks the setting '{name}'")
    return params[name]


@contextmanager
def dvc_lock(repo: str | os.PathLike = ".") -> Iterator[None]:
    """Hold DVC's repository lock (if ``repo`` is a DVC repository): refused while a
    ``dvc repro`` runs there, which would otherwise record settings it did not use."""
    lock_path = Path(repo) / ".dvc" / "tmp" / "lock"
    if not lock_path.parent.parent.is_dir():
        yield
        return
    from dvc.lock import Lock, LockError

    lock_path.parent.mkdir(exist_ok=True)
    lock = Lock(str(lock_path))
    try:
        lock.lock()
    except LockError as exc:
        raise ParamsError("a DVC command (dvc repro?) is running in this repository: "
                          "params.yaml is not rewritten under it; wait for it to end") from exc
    try:
        yield
    finally:
        lock.unlock()


def load_settings(path: str | os.PathLike = "params.yaml") -> Settings:
    """params.yaml, read and checked (a stage's first step)."""
    return Settings.from_params(load_params(path))
