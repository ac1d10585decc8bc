"""MuJoCo training throughput, measured in one run on one core: the raw simulator, SB3 PPO on
the true reward, and our GAIL (PPO + discriminator reward) at the same PPO settings.

    python benchmarks/mujoco_throughput.py [--scenario hopper] [--steps 65536] [KEY=VALUE ...]

KEY=VALUE pairs override the composed settings, e.g. ``gail.n_epochs=5`` to time another
recipe.

* raw gymnasium env: ``gym.make("Hopper-v5")`` stepped with uniform random actions (resets
  included), the simulator as users meet it; measured right before each of our GAIL's
  ``--repeats`` runs, since the machine's speed drifts during a run;
* bare ``mujoco.mj_step``: the same model stepped frame-skip times per action, no Python env
  around it (no resets, obs or reward): the physics alone;
* raw target vector env: our ``MujocoVectorEnv`` with the scenario's n_envs, same actions;
* SB3 PPO: ``PPO("MlpPolicy")`` on SB3's ``DummyVecEnv`` of the v5 env, true reward, the
  scenario's gail settings (n_envs, n_steps, batch_size, n_epochs, net);
* our GAIL: ``train_gail`` in the target env at those settings, demonstrations = random-action
  transitions of the target (only their count matters for speed).

Prints steps/s (medians over the repeats) and the ratio of each to the raw gymnasium env; the
headline GAIL / raw is the median of the ratios of each GAIL run to the raw env measured just
before it.
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import mujoco
import numpy as np
import torch
from gymnasium.vector import VectorEnv
from stable_baselines3.common.env_util import make_vec_env

from oodil.adversarial.gail import make_ppo, train_gail
from oodil.config.compose import compose
from oodil.config.settings import GAILConfig
from oodil.envs.mujoco_dynamics import ENV_IDS, make_mujoco_env
from oodil.envs.mujoco_vector import MujocoVectorEnv
from oodil.reporting.tables import format_table
from oodil.scenarios import target_env


def raw_single(scenario: str, dynamics: dict, steps: int) -> float:
    return random_action_rate(make_mujoco_env(scenario, dynamics), steps)


def random_action_rate(env: gym.Env, steps: int) -> float:
    """Steps/s of one env under uniform random actions, resets included."""
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, *env.action_space.shape))
    start = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - start)


def bare_mj_step(scenario: str, dynamics: dict, steps: int) -> float:
    """Env steps/s of ``mujoco.mj_step`` alone on the env's compiled model."""
    env = make_mujoco_env(scenario, dynamics).unwrapped
    env.reset(seed=0)
    model, data = env.model, env.data
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, model.nu))
    start = time.perf_counter()
    for a in actions:
        data.ctrl[:] = a
        mujoco.mj_step(model, data, nstep=env.frame_skip)
    return steps / (time.perf_counter() - start)


def raw_vector(scenario: str, dynamics: dict, n_envs: int, steps: int) -> float:
    return vector_random_action_rate(MujocoVectorEnv(n_envs, scenario, dynamics), steps)


def vector_random_action_rate(env: VectorEnv, steps: int) -> float:
    """Steps/s (all envs together) of a vector env under uniform random actions."""
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    shape = (env.num_envs, *env.single_action_space.shape)
    start = time.perf_counter()
    for _ in range(steps // env.num_envs):
        env.step(rng.uniform(-1, 1, shape))
    return (steps // env.num_envs) * env.num_envs / (time.perf_counter() - start)


def sb3_ppo(scenario: str, dynamics: dict, cfg: GAILConfig, steps: int) -> float:
    venv = make_vec_env(lambda: gym.wrappers.TimeLimit(make_mujoco_env(scenario, dynamics),
                                                       1000), n_envs=cfg.n_envs, seed=0)
    model = make_ppo(cfg, venv, seed=0)  # the same PPO settings our GAIL uses
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    return model.num_timesteps / (time.perf_counter() - start)


def our_gail(params: dict, cfg: GAILConfig, steps: int) -> float:
    env = target_env(params)
    vec = env.make(64)
    obs, _ = vec.reset(seed=1)
    rng = np.random.default_rng(1)
    s, s_next = [], []
    for _ in range(200):  # 12,800 demonstration transitions
        nxt, _, _, _, info = vec.step(rng.uniform(-1, 1, (64, *vec.single_action_space.shape)))
        done = info.get("_final_obs", np.zeros(64, bool))
        true_next = np.where(done[:, None], info.get("final_obs", nxt), nxt)
        s.append(obs)
        s_next.append(true_next)
        obs = nxt
    result = train_gail(env.make, np.concatenate(s), np.concatenate(s_next), None, cfg, steps,
                        seed=0)
    return result.env_steps / result.seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", default="hopper", choices=list(ENV_IDS))
    parser.add_argument("--steps", type=int, default=65_536, help="training steps per learner")
    parser.add_argument("--repeats", type=int, default=3,
                        help="(raw env, our GAIL) pairs, interleaved; medians are reported")
    parser.add_argument("overrides", nargs="*", metavar="KEY=VALUE",
                        help="settings over the scenario's, e.g. gail.n_epochs=5")
    args = parser.parse_args()
    torch.set_num_threads(1)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    params = compose([f"scenario={args.scenario}", *args.overrides])
    cfg = GAILConfig.from_params(params["gail"])
    dynamics = dict(params[args.scenario]["target"])
    bare = bare_mj_step(args.scenario, dynamics, 20_000)
    vector = raw_vector(args.scenario, dynamics, cfg.n_envs, 20_000)
    ppo = sb3_ppo(args.scenario, dynamics, cfg, args.steps)
    raws, gails = [], []
    for _ in range(args.repeats):
        raws.append(raw_single(args.scenario, dynamics, 20_000))
        gails.append(our_gail(params, cfg, args.steps))
    raw, gail = float(np.median(raws)), float(np.median(gails))
    ratio = float(np.median(np.array(gails) / np.array(raws)))
    rows = [(f"raw gymnasium env (single, random actions; median of {len(raws)})", raw),
            ("bare mujoco.mj_step on the same model (physics only)", bare),
            (f"raw target vector env (N={cfg.n_envs}, random actions)", vector),
            ("SB3 PPO, true reward, DummyVecEnv", ppo),
            (f"our GAIL (PPO + discriminator; median of {len(gails)})", gail)]
    print(f"{ENV_IDS[args.scenario]}, target {dynamics}, one core, PPO: n_envs {cfg.n_envs}, "
          f"n_steps {cfg.n_steps}, batch {cfg.batch_size}, epochs {cfg.n_epochs}, net "
          f"{list(cfg.policy_hidden)}; discriminator {list(cfg.disc_hidden)}, "
          f"{cfg.disc_updates} updates/rollout")
    print(format_table([{"what": name, "steps/s": round(rate), "ratio to raw": round(rate / raw,
                                                                                     3)}
                        for name, rate in rows]))
    print(f"(raw env, our GAIL) runs: "
          f"{', '.join(f'({r:.0f}, {g:.0f})' for r, g in zip(raws, gails, strict=True))} steps/s")
    print(f"our GAIL / raw gymnasium env: {ratio:.3f} (median over the {len(raws)} pairs); "
          f"our GAIL / SB3 PPO: {gail / ppo:.3f}; our GAIL / bare mj_step: {gail / bare:.3f}")


if __name__ == "__main__":
    main()
