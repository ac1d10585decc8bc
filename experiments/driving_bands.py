"""Success of a saved Driving policy per start band (left, middle, right).

    python experiments/driving_bands.py POLICY.zip [--pool mixed] [--seed 101] [--episodes 150]

Drives ``--episodes`` deterministic episodes of the target (the pool's scenario settings) from
seeded starts and prints, per start band, the episodes, the success rate, the mean length and
the mean y where the episodes ended (a crash at y ≈ 22.5 is the first obstacle row).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


from oodil.config.compose import compose
from oodil.envs.driving_world import start_band
from oodil.imitators import load_policy
from oodil.scenarios import target_env
from oodil.scenarios.driving import START_BAND_NAMES


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("policy", type=Path)
    parser.add_argument("--pool", default="paper")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--episodes", type=int, default=150)
    parser.add_argument("--eval-seed", type=int, default=12345)
    args = parser.parse_args()
    params = compose(["scenario=driving", f"driving_pool={args.pool}", f"seed={args.seed}"])
    n = args.episodes
    env = target_env(params).make(n)
    model = load_policy(args.policy)
    obs, _ = env.reset(seed=args.eval_seed)
    band = start_band(env.sim_states()[:, 0])
    running = np.ones(n, bool)
    length, success, end_y = np.zeros(n, int), np.zeros(n, bool), np.zeros(n)
    while running.any():
        before = env.sim_states()[:, 1].copy()
        obs, _, term, trunc, info = env.step(model.predict(obs, deterministic=True)[0])
        done = (term | trunc) & running
        end_y[done] = before[done]
        if done.any():
            success[done] = info["success"][done]
        length[running] += 1
        running &= ~done
    for b, name in enumerate(START_BAND_NAMES):
        m = band == b
        print(f"{name}: {m.sum()} episodes, success {success[m].mean():.2f}, "
              f"length {length[m].mean():.0f}, ended at y {end_y[m].mean():.1f}")


if __name__ == "__main__":
    main()
