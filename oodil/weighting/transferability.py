"""From a discriminator's logits to transferability weights (``transfer.score``).

D_k(s, s') = σ(logit) is the probability that cluster k's imitator produced a transition.
The rules, each giving one weight per transition:

- ``transition``: D_k(s, s') itself (Eq. 6 read literally).
- ``trajectory_logit``: σ(mean over the trajectory of D_k's logit), copied to each of its
  transitions: the authors' code (``carlo/setup/feasibility_utils.py``).
- ``trajectory``: the geometric mean of D_k over the trajectory (a trajectory is reproducible
  only if all its transitions are).
- ``trajectory_mean``: the arithmetic mean of D_k over the trajectory.

The three trajectory rules give every transition of a path the same weight, so a path's
later segments are drawn as often as its start (docs/protocol.md: why).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from oodil.data.weights import runs

_FLOOR = 1e-6  # D of a float32 sigmoid can round to 0; log needs a floor
Rule = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]  # logits, starts, counts


def sigmoid(logit: np.ndarray) -> np.ndarray:
    x = np.asarray(logit, dtype=np.float64)
    return np.exp(-np.logaddexp(0.0, -x))


def _sigmoid_of_mean_logit(logits: np.ndarray, starts: np.ndarray, counts: np.ndarray
                           ) -> np.ndarray:
    return sigmoid(np.add.reduceat(logits, starts) / counts)


def _geometric_mean(logits: np.ndarray, starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    log_d = np.log(np.clip(sigmoid(logits), _FLOOR, 1.0))
    return np.exp(np.add.reduceat(log_d, starts) / counts)


def _arithmetic_mean(logits: np.ndarray, starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    return np.add.reduceat(sigmoid(logits), starts) / counts


TRAJECTORY_RULES: dict[str, Rule] = {"trajectory_logit": _sigmoid_of_mean_logit,
                                     "trajectory": _geometric_mean,
                                     "trajectory_mean": _arithmetic_mean}


def transferability(logits: np.ndarray, traj: np.ndarray, score: str) -> np.ndarray:
    """Weights per transition from D_k's ``logits`` per transition under rule ``score`` (a
    name of ``transfer.score``, checked where settings or ``scorer.json`` are read); ``traj``:
    each transition's trajectory index, sorted."""
    logits = np.asarray(logits, dtype=np.float64)
    if score == "transition":
        return sigmoid(logits).astype(np.float32)
    starts, counts = runs(traj)
    return np.repeat(TRAJECTORY_RULES[score](logits, starts, counts), counts).astype(np.float32)
