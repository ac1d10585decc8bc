"""Does a saved HalfCheetah expert run, or somersault? Its gait on its own dynamics.

    python experiments/halfcheetah_expert_gaits.py FOLDER... [--episodes 3] [--seed 123]
        [--never-fall]

Each FOLDER is an expert as the experts stage writes it (``expert.json`` names its dynamics).
Rolls ``--episodes`` deterministic episodes of up to 1000 steps out on the expert's own
dynamics (which end once it tips past its ``max_pitch`` if it has one; ``--never-fall``: they
run on) and prints per expert: the returns, the episode lengths, the share of states upside
down (|pitch| > π/2), the range of
the torso pitch (rad; a running gait stays within about ±1.5, a somersaulting one winds up by
2π per turn), the mean forward velocity and the range of the torso height.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from oodil.reporting.tables import format_table
from oodil.scenarios.experts import Expert, rollout_demos

# HalfCheetah-v5's observation without x: qpos[1:] (rootz, rooty, 6 joints) ‖ qvel (9).
HEIGHT, PITCH, FORWARD_VELOCITY = 0, 1, 8


def gait(folder: Path, episodes: int, seed: int, never_fall: bool) -> dict:
    record = json.loads((folder / "expert.json").read_text())
    dynamics = {"leg_force": record["leg_force"]}
    if record.get("max_pitch") is not None and not never_fall:
        dynamics["max_pitch"] = record["max_pitch"]
    demos, returns, _ = rollout_demos(Expert(folder), "halfcheetah", dynamics, episodes,
                                      seed=seed, source=record["source"], steps=1000)
    pitch, height = demos.obs[:, PITCH], demos.obs[:, HEIGHT]
    return {"expert": str(folder), "leg_force": tuple(record["leg_force"]),
            "target_kl": record.get("trpo", {}).get("target_kl", "?"),
            "max_pitch": dynamics.get("max_pitch", "-"),
            "returns": " ".join(f"{r:.0f}" for r in returns),
            "lengths": " ".join(str(n) for n in demos.lengths - 1),
            "upside down": round(float(np.mean(np.abs(pitch) > np.pi / 2)), 2),
            "pitch range": f"{pitch.min():.1f}..{pitch.max():.1f}",
            "forward velocity": round(float(demos.obs[:, FORWARD_VELOCITY].mean()), 1),
            "height range": f"{height.min():.2f}..{height.max():.2f}"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folders", nargs="+", type=Path)
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--seed", type=int, default=123)
    parser.add_argument("--never-fall", action="store_true",
                        help="ignore the expert's max_pitch: its episodes run their 1000 steps")
    args = parser.parse_args()
    print(format_table([gait(f, args.episodes, args.seed, args.never_fall)
                        for f in args.folders]))


if __name__ == "__main__":
    main()
