"""The final policy (paper Eqs. 7-8): an imitator (``imitate.algorithm``) whose demonstration
batches follow p_w ∝ w.

One job per (method, seed). The learning curve evaluates the deterministic policy on the
target's true reward at fixed steps and fixed seeds: for plotting only, never for choosing what
is kept. The policy saved is the one at the end of training, or the checkpoint that
``imitate.select`` chooses without the reward (``oodil.adversarial.selection``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from oodil.adversarial.adversary import save_adversarial
from oodil.adversarial.discriminator import load_discriminator
from oodil.adversarial.selection import KEEP_LAST, Selection
from oodil.data.demos import Demonstrations
from oodil.data.weights import Weights
from oodil.envs.target import TargetEnv
from oodil.imitators import IMITATORS, Imitator, load_policy
from oodil.policy.evaluation import evaluate
from oodil.runtime.job_cache import cached_result
from oodil.runtime.jobs import DeclaresFiles
from oodil.runtime.progress import step_printer


@dataclass(frozen=True)
class ImitateJob(DeclaresFiles):
    INPUTS = ("init_policy", "init_discriminator")
    OUTPUT = ("out_path", "file")
    method: str
    seed: int
    s: np.ndarray
    s_next: np.ndarray
    weights: np.ndarray  # one per transition, aligned with (s, s_next)
    env: TargetEnv
    imitator: Imitator
    steps: int
    eval_every: int
    eval_episodes: int
    eval_seed: int
    out_path: str  # the SB3 zip to write
    init_policy: str | None = None  # a saved policy to fine-tune instead of starting afresh
    init_discriminator: str | None = None  # and the discriminator trained with it
    terminal: np.ndarray | None = None  # per transition: s' ended its trajectory by termination
    holdout: np.ndarray | None = None  # per transition: held out to choose the checkpoint kept
    selection: Selection = KEEP_LAST  # which checkpoint is kept (with holdout)
    traj: np.ndarray | None = None  # per transition: its trajectory (closest_length's reference)

    def run(self) -> ImitateResult:
        return run_imitate_job(self)


@cached_result
@dataclass(frozen=True)
class ImitateResult:
    method: str
    seed: int
    curve: list[dict]
    env_steps: int
    seconds: float
    selection: dict | None = None

    @property
    def part(self) -> dict:
        return {"seed": self.seed}


def aligned_transitions(demos: Demonstrations, weights: Weights
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, s', w) for every transition, checking the weights file matches the demonstrations."""
    rows, traj = demos.transition_index()
    t = rows - demos.offsets[traj]
    if (len(weights.weight) != len(rows) or not np.array_equal(weights.traj_id,
                                                                demos.traj_id[traj])
            or not np.array_equal(weights.t, t)):
        raise ValueError("the weights file does not match the demonstrations (one row per "
                         "transition, same traj_id and t order); re-run the transfer stage")
    return (*demos.transitions(rows), weights.weight.astype(np.float64))


def discriminator_path(policy_zip: str | Path) -> Path:
    """Where the discriminator trained with a policy is kept: beside it."""
    p = Path(policy_zip)
    return p.with_name(p.stem + "_discriminator.pt")


def initial_policy(path: str, imitator: Imitator) -> object:
    """The saved policy to fine-tune, refused unless ``imitator``'s algorithm made it."""
    model = load_policy(path)
    expected = IMITATORS[imitator.name].sb3_class
    if not isinstance(model, expected):
        raise ValueError(f"{path} is a {type(model).__name__} policy; {imitator.name} "
                         f"fine-tunes {expected.__name__} policies only")
    return model


def run_imitate_job(job: ImitateJob) -> ImitateResult:
    def evaluator(model: object, _disc: object) -> dict:
        r = evaluate(lambda o: model.predict(o, deterministic=True)[0], job.env.make,
                     job.eval_episodes, job.eval_seed)
        s = r.summary()
        return {"return_mean": s["return_mean"], "success_rate": s["success_rate"]}

    weights, checkpoints = job.selection.checkpoints(job.s, job.s_next, job.weights,
                                                     job.holdout, job.steps, job.seed,
                                                     traj=job.traj, make_env=job.env.make)
    if checkpoints is not None and not weights.sum() > 0:
        raise ValueError(f"{job.method}: every demonstration it weighs is held out")
    init = initial_policy(job.init_policy, job.imitator) if job.init_policy else None
    disc = (load_discriminator(job.init_discriminator)
            if job.init_discriminator and Path(job.init_discriminator).exists() else None)
    result = job.imitator.train(
        job.env.make, job.s, job.s_next, weights, job.steps, job.seed,
        evaluator=evaluator if job.eval_every else None, eval_every=job.eval_every,
        init_policy=init, init_discriminator=disc, demo_terminal=job.terminal,
        checkpoints=checkpoints,
        progress=step_printer(f"imitate {job.method} seed {job.seed}", job.steps, every=0.2))
    out = Path(job.out_path)
    save_adversarial(result, out, discriminator_path(out), out.with_suffix(".json"),
                     {"method": job.method, "seed": job.seed, "algorithm": job.imitator.name})
    return ImitateResult(job.method, job.seed, result.curve, result.env_steps, result.seconds,
                         result.selection)
