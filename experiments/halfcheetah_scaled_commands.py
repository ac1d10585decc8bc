"""Can the full-force HalfCheetah target reproduce its leg-force-discounted sources?

    python experiments/halfcheetah_scaled_commands.py [--steps 200] [--episodes 5]

A HalfCheetah source with factors (γf, γb) applies torque gear·γ·u for a command u in [−1, 1].
The target (γ = 1) applies gear·u', so the command u' = γ·u (inside [−1, 1] whenever γ <= 1)
gives the same torque: every trajectory of a weaker source is one the target can make. This
script checks it on the simulator: from the same stored `sim_state`, the source under random
commands and the target under the scaled commands, side by side; it prints the largest state
difference over the first 10 steps (rounding only, if the claim holds), the step at which
chaos has grown that rounding past 1e-3, and for contrast the difference after 10 steps when
the target is given the source's commands unscaled. No expert or reward is involved.
"""

from __future__ import annotations

import argparse

import numpy as np

from oodil.config.compose import compose
from oodil.envs.mujoco_dynamics import make_mujoco_env
from oodil.reporting.tables import format_table


def compare(factors: tuple[float, float], steps: int, episodes: int) -> dict:
    front, back = factors
    source = make_mujoco_env("halfcheetah", {"leg_force": [front, back]}, include_x=True)
    scaled = make_mujoco_env("halfcheetah", {"leg_force": [1.0, 1.0]}, include_x=True)
    unscaled = make_mujoco_env("halfcheetah", {"leg_force": [1.0, 1.0]}, include_x=True)
    model = source.unwrapped.model
    # γ per actuator, read back from the gears `apply_dynamics` compiled into each model
    scale = model.actuator_gear[:, 0] / scaled.unwrapped.model.actuator_gear[:, 0]
    rng = np.random.default_rng(0)
    early, unscaled_err, diverge = 0.0, [], []
    for ep in range(episodes):
        _, info = source.reset(seed=ep)
        for env in (scaled, unscaled):
            env.reset(options={"state": info["sim_state"]})
        first_big = steps
        for t in range(steps):
            u = rng.uniform(-1.0, 1.0, model.nu)
            obs, *_ = source.step(u)
            err = float(np.abs(scaled.step(u * scale)[0] - obs).max())
            raw = float(np.abs(unscaled.step(u)[0] - obs).max())
            if t < 10:
                early = max(early, err)
            if t == 9:
                unscaled_err.append(raw)
            if err > 1e-3 and first_big == steps:
                first_big = t
        diverge.append(first_big)
    return {"source (γf, γb)": f"({front:g}, {back:g})",
            "scaled: max |Δstate|, steps 1-10": f"{early:.1e}",
            "scaled: first step |Δstate| > 1e-3": "–".join(
                str(t) if t < steps else f"none in {steps}" for t in (min(diverge), max(diverge))),
            "unscaled: |Δstate| at step 10": f"{np.mean(unscaled_err):.2f}"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--episodes", type=int, default=5)
    args = parser.parse_args()
    sources = compose(["scenario=halfcheetah"])["halfcheetah"]["sources"]
    rows = [compare(tuple(s["leg_force"]), args.steps, args.episodes) for s in sources.values()]
    print(format_table(rows))


if __name__ == "__main__":
    main()
