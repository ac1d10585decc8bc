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
    for row in band_success(load_policy(args.policy), target_env(params).make, args.episodes,
                            args.eval_seed):
        print(f"{row['band']}: {row['episodes']} episodes, success {row['success']:.2f}, "
              f"length {row['length']:.0f}, ended at y {row['end_y']:.1f}")


def band_success(model, make_env, n: int, seed: int) -> list[dict]:
    """Per start band: episodes, success rate, mean length and mean y where they ended, of
    ``n`` deterministic episodes of ``model`` from seeded starts."""
    env = make_env(n)
    obs, _ = env.reset(seed=seed)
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
    env.close()
    return [{"band": name, "episodes": int((band == b).sum()),
             "success": round(float(success[band == b].mean()), 3),
             "length": round(float(length[band == b].mean()), 1),
             "end_y": round(float(end_y[band == b].mean()), 2)}
            for b, name in enumerate(START_BAND_NAMES)]

if __name__ == "__main__":
    main()
