"""Try a generator for one MuJoCo source's expert: TRPO (the experts stage's recipe), SAC, TD3
or TQC (rl-zoo's Hopper settings), on that source's own dynamics and true reward only, in one
torch thread, evaluated every ``--eval-every`` steps by deterministic episodes on the same
dynamics (return and episode length: the only things the choice may look at).

    python experiments/expert_tries.py hopper gravity_9p8 sac --steps 300000 --seed 0 \
        --out /tmp/tries/sac_s0

writes ``<out>/curve.json`` (steps, seconds, return and length at every evaluation) and the
model at each evaluation and the end (``policy_<steps>.zip``, ``policy.zip``, and the
normaliser beside each for TRPO).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from functools import partial
from pathlib import Path

import numpy as np
from sb3_contrib import TQC
from stable_baselines3 import SAC, TD3
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import VecNormalize

from oodil import scenarios
from oodil.config.compose import compose
from oodil.config.settings import Settings
from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.runtime.threads import one_torch_thread
from oodil.scenarios.experts import train_expert

EVAL_SEED = 10_000


def evaluate(model, scenario: str, dynamics: dict, episodes: int,
             norm: VecNormalize | None) -> tuple[float, float, float]:
    """Mean return, its std and mean length of deterministic episodes on ``dynamics``."""
    env = make_mujoco_env(scenario, dynamics)
    returns, lengths = [], []
    for i in range(episodes):
        obs, _ = env.reset(seed=EVAL_SEED + i)
        total, steps, done = 0.0, 0, False
        while not done:
            x = norm.normalize_obs(obs) if norm is not None else obs
            action, _ = model.predict(x, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total, steps, done = total + float(reward), steps + 1, terminated or truncated
        returns.append(total)
        lengths.append(steps)
    env.close()
    return float(np.mean(returns)), float(np.std(returns)), float(np.mean(lengths))


class Curve(BaseCallback):
    def __init__(self, every: int, evaluate_now, out: Path) -> None:
        super().__init__()
        self.every, self.evaluate_now, self.out = every, evaluate_now, out
        self.start = time.perf_counter()
        self.next = every
        self.points: list[dict] = []

    def record(self) -> None:
        seconds = time.perf_counter() - self.start
        ret, std, length = self.evaluate_now(self.model)
        self.points.append({"steps": int(self.num_timesteps), "seconds": round(seconds, 1),
                            "return": round(ret, 1), "return_std": round(std, 1),
                            "length": round(length, 1)})
        print(json.dumps(self.points[-1]), flush=True)
        self.model.save(str(self.out / f"policy_{self.num_timesteps}.zip"))
        norm = self.model.get_vec_normalize_env()
        if norm is not None:
            norm.save(str(self.out / f"vecnormalize_{self.num_timesteps}.pkl"))
        (self.out / "curve.json").write_text(json.dumps(self.points, indent=1))

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.next:
            self.next += self.every
            self.record()
        return True


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario")
    ap.add_argument("source")
    ap.add_argument("algo", choices=["trpo", "sac", "td3", "tqc"])
    ap.add_argument("--steps", type=int, default=300_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--eval-every", type=int, default=25_000)
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--gamma", type=float, default=None,
                    help="TRPO's discount (default: the experts block's)")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    settings = Settings.from_params(compose([f"scenario={args.scenario}"]))
    dynamics = scenarios.build(settings.params).source(args.source).dynamics

    def evaluate_now(model):
        return evaluate(model, args.scenario, dynamics, args.episodes,
                        model.get_vec_normalize_env())

    curve = Curve(args.eval_every, evaluate_now, args.out)
    with one_torch_thread():
        if args.algo == "trpo":
            cfg = replace(settings.experts, steps=args.steps)
            if args.gamma is not None:
                cfg = replace(cfg, gamma=args.gamma)
            model, norm = train_expert(args.scenario, dynamics, cfg, args.seed, callback=curve)
            norm.save(str(args.out / "vecnormalize.pkl"))
        else:
            venv = make_vec_env(partial(make_mujoco_env, args.scenario, dynamics), n_envs=1,
                                seed=args.seed)
            common = {"learning_starts": 10_000, "seed": args.seed, "device": "cpu",
                      "verbose": 0, "policy_kwargs": {"net_arch": [256, 256]}}
            if args.algo == "sac":
                model = SAC("MlpPolicy", venv, **common)
            elif args.algo == "tqc":
                model = TQC("MlpPolicy", venv, top_quantiles_to_drop_per_net=5, **common)
            else:
                noise = NormalActionNoise(np.zeros(venv.action_space.shape),
                                          0.1 * np.ones(venv.action_space.shape))
                model = TD3("MlpPolicy", venv, action_noise=noise, **common)
            model.learn(total_timesteps=args.steps, callback=curve)
        if not curve.points or curve.points[-1]["steps"] != model.num_timesteps:
            curve.record()
        model.save(str(args.out / "policy.zip"))


if __name__ == "__main__":
    main()
