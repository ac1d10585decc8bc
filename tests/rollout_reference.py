"""The rule MuJoCo demonstrations follow, written the plain way: episode i alone in a gymnasium
env reset with seed + i, each action SB3's ``predict`` on that observation alone (the demos
stage's loop before it rolled episodes out side by side). The oracle of tests/test_experts.py
and the baseline arm of benchmarks/expert_rollouts.py."""

from __future__ import annotations

import numpy as np

from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.scenarios.experts import Expert


def one_episode_after_another(expert: Expert, scenario: str, dynamics: dict, n: int,
                              seed: int, steps: int, include_x: bool = False
                              ) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """``Demonstrations``' arrays by name (traj_id from 0) and each episode's return."""
    env = make_mujoco_env(scenario, dynamics, include_x=True)
    first = 0 if include_x else 1
    obs_l, state_l, act_l, rew_l, lengths, returns = [], [], [], [], [], []
    for i in range(n):
        obs, info = env.reset(seed=seed + i)
        o, s, a, r = [obs[first:]], [info["sim_state"]], [], []
        for _ in range(steps):
            x = np.clip((obs[1:] - expert.obs_rms.mean)
                        / np.sqrt(expert.obs_rms.var + expert.eps), -expert.clip, expert.clip)
            action = expert.model.predict(x[None], deterministic=True)[0][0]
            obs, reward, terminated, truncated, info = env.step(action)
            o.append(obs[first:])
            s.append(info["sim_state"])
            a.append(action)
            r.append(reward)
            if terminated or truncated:
                break
        obs_l += o
        state_l += s
        act_l += [*a, np.full_like(a[0], np.nan)]
        rew_l += [*r, np.nan]
        lengths.append(len(o))
        returns.append(float(np.nansum([*r, np.nan])))
    env.close()
    arrays = {"traj_id": np.arange(n, dtype=np.int64),
              "offsets": np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
              "obs": np.asarray(obs_l, np.float32), "sim_state": np.asarray(state_l),
              "action": np.asarray(act_l, np.float32), "reward": np.asarray(rew_l, np.float32)}
    return arrays, np.asarray(returns)
