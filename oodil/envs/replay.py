"""Can the target make a demonstrated transition? Replay from the demonstration's sim_state.

For a transition (s, s') with the simulator state behind s, the target is reset to that state
and the in-limit command that best reaches s' is searched for: bounded least squares over the
command (``scipy.optimize.least_squares``, finite differences, bounds = the target's action
space) from several starts. What is left is
the tracking error, reported relative to the demonstrated change, ‖ŝ' − s'‖ / ‖s' − s‖: 0 when
the target can make the step, about 1 or more when it cannot get closer than standing still.

State-only: the source's own commands are never used, so the answer holds for any
demonstrator, whatever its action space.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

DELTA = 1e-2  # finite-difference step of the commands


def step_from(env, sim_state: np.ndarray, action: np.ndarray) -> np.ndarray:
    """The observation one target step after ``sim_state`` under ``action``."""
    env.reset(options={"state": sim_state})
    return np.asarray(env.step(action)[0], dtype=np.float64)


def best_command(env, sim_state: np.ndarray, s_next: np.ndarray, starts: int = 3,
                 seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(command, the observation it reaches): the in-limit command nearest ``s_next``, the
    best of bounded least-squares searches from the zero command and ``starts - 1`` random
    ones (contacts make one step's map non-smooth, so one start can stall)."""
    low, high = env.action_space.low.astype(np.float64), env.action_space.high.astype(np.float64)
    rng = np.random.default_rng(seed)
    best_u, best_reached, best_err = None, None, np.inf
    for k in range(starts):
        u0 = np.clip(np.zeros_like(low), low, high) if k == 0 else rng.uniform(low, high)
        fit = least_squares(lambda u: step_from(env, sim_state, u) - s_next, u0,
                            bounds=(low, high), diff_step=DELTA, max_nfev=60)
        reached = step_from(env, sim_state, fit.x)
        err = float(np.linalg.norm(reached - s_next))
        if err < best_err:
            best_u, best_reached, best_err = fit.x, reached, err
        if best_err < 1e-6:
            break
    return best_u, best_reached


def tracking_errors(env, sim_states: np.ndarray, s: np.ndarray, s_next: np.ndarray
                    ) -> np.ndarray:
    """Per transition: ‖ŝ' − s'‖ / ‖s' − s‖ for the best in-limit command from its state."""
    out = np.empty(len(s))
    for i in range(len(s)):
        _, reached = best_command(env, sim_states[i], s_next[i])
        change = max(float(np.linalg.norm(s_next[i] - s[i])), 1e-9)
        out[i] = float(np.linalg.norm(reached - s_next[i])) / change
    return out
