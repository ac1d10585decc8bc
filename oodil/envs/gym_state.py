"""A gymnasium env's simulator state, read and set, where the env exposes a setter.

MuJoCo envs: ``qpos ‖ qvel``, set with ``set_state(qpos, qvel)``. Classic control:
``unwrapped.state``, set by assignment, the observation rebuilt by the env's own
``_get_obs``/``_get_ob`` (or the state itself). An env counts as having a setter only if setting
the state it reports gives back the observation it showed; the reset-to-state baselines need one.
"""

from __future__ import annotations

import gymnasium
import numpy as np

OBS_BUILDERS = ("_get_obs", "_get_ob")


def _is_mujoco(u: object) -> bool:
    return hasattr(u, "set_state") and hasattr(getattr(u, "data", None), "qpos")


def get_sim_state(env: gymnasium.Env) -> np.ndarray:
    """The env's state as a float64 vector."""
    u = env.unwrapped
    if _is_mujoco(u):
        return np.concatenate([u.data.qpos, u.data.qvel]).astype(np.float64)
    return np.asarray(u.state, dtype=np.float64).reshape(-1).copy()


def set_sim_state(env: gymnasium.Env, state: np.ndarray) -> np.ndarray:
    """Put the env in ``state`` (from ``get_sim_state``); the observation it now shows."""
    u = env.unwrapped
    state = np.asarray(state, dtype=np.float64).reshape(-1)
    if _is_mujoco(u):
        nq, nv = u.model.nq, u.model.nv
        if len(state) != nq + nv:
            raise ValueError(f"sim_state must have {nq + nv} values (qpos ‖ qvel), "
                             f"got {len(state)}")
        u.set_state(state[:nq], state[nq:])
        return np.asarray(u._get_obs(), dtype=np.float32)
    old = np.asarray(u.state)
    if old.size != len(state):
        raise ValueError(f"sim_state must have {old.size} values, got {len(state)}")
    u.state = state.reshape(old.shape).astype(old.dtype)
    for name in OBS_BUILDERS:
        if hasattr(u, name):
            return np.asarray(getattr(u, name)(), dtype=np.float32)
    return np.asarray(u.state, dtype=np.float32).reshape(-1)


def sim_state_size(env: gymnasium.Env) -> int | None:
    """Values in the env's sim_state if it has a setter that round-trips its observation
    (checked after ``reset(seed=0)``), else None."""
    obs, _ = env.reset(seed=0)
    u = env.unwrapped
    if not (_is_mujoco(u) or getattr(u, "state", None) is not None):
        return None
    try:
        state = get_sim_state(env)
        back = set_sim_state(env, state)
    except (TypeError, ValueError, AttributeError):
        return None
    if back.shape != np.shape(obs) or not np.allclose(back, obs, atol=1e-6):
        return None
    return len(state)
