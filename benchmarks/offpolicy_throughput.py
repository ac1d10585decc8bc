"""Off-policy generator throughput on one core: SB3 SAC (torch) against sbx-rl SAC (JAX), in
the scenario's target vector env, at several update-to-data ratios; then our whole DAC
(``train_dac``: SAC, relabelled batches and discriminator steps) at the same geometries.

    python benchmarks/offpolicy_throughput.py [--scenario hopper] [--steps 4000] [--only dac]

Each SAC arm learns ``--steps`` env steps after 1,000 random ones (``learning_starts``) on a
reward of zeros (only the generator's cost); the figure is env steps/s and gradient updates/s
over the learning part. ``n_envs`` copies step together and every vector step is followed by
``gradient_steps`` updates: UTD = gradient_steps / n_envs. sbx arms need ``pip install
sbx-rl`` (they are skipped without it). A DAC arm trains ``--steps`` env steps after its
1,000 random ones on random-action demonstrations of the target (only their count matters
for speed), one discriminator step per vector step of the same width as the networks.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import time

import torch

from oodil.adversarial.vec_env import ImitationVecEnv
from oodil.config.compose import compose
from oodil.reporting.tables import format_table
from oodil.scenarios import target_env

DAC_ARMS = [  # (n_envs, gradient_steps, net)
    (4, 1, (256, 256)),
    (4, 1, (128, 128)),
    (8, 1, (128, 128)),
]
ARMS = [  # (library, n_envs, gradient_steps, net)
    ("sb3", 1, 1, (256, 256)),
    ("sb3", 4, 1, (256, 256)),
    ("sb3", 8, 2, (256, 256)),
    ("sb3", 4, 1, (128, 128)),
    ("sbx", 1, 1, (256, 256)),
    ("sbx", 4, 1, (256, 256)),
    ("sbx", 8, 2, (256, 256)),
]


def rate(library: str, params: dict, n_envs: int, gradient_steps: int, net: tuple[int, ...],
         steps: int) -> tuple[float, float]:
    """(env steps/s, updates/s) after learning starts."""
    if library == "sbx":
        from sbx import SAC
    else:
        from stable_baselines3 import SAC
    venv = ImitationVecEnv(target_env(params).make(n_envs))
    venv.seed(0)
    model = SAC("MlpPolicy", venv, learning_starts=1000, batch_size=256, train_freq=1,
                gradient_steps=gradient_steps, policy_kwargs={"net_arch": list(net)}, seed=0,
                verbose=0, **({"device": "cpu"} if library == "sb3" else {}))
    model.learn(total_timesteps=1000 + 256)  # warm-up: JIT compilation, first updates
    start, before = time.perf_counter(), model.num_timesteps
    model.learn(total_timesteps=steps, reset_num_timesteps=False)
    seconds = time.perf_counter() - start
    env_steps = model.num_timesteps - before
    venv.close()
    return env_steps / seconds, env_steps / n_envs * gradient_steps / seconds


def dac_rate(params: dict, n_envs: int, gradient_steps: int, net: tuple[int, ...],
             steps: int) -> float:
    """Env steps/s of ``train_dac`` after its random steps."""
    import dataclasses

    import numpy as np

    from oodil.adversarial.dac import train_dac
    from oodil.config.settings import Settings

    env = target_env(params)
    vec = env.make(16)
    obs, _ = vec.reset(seed=1)
    rng = np.random.default_rng(1)
    s = [obs]
    for _ in range(200):  # 3,200 demonstration states
        s.append(vec.step(rng.uniform(-1, 1, (16, *vec.single_action_space.shape)))[0])
    vec.close()
    states = np.concatenate(s).astype(np.float32)
    dac = Settings.from_params(params).dac
    cfg = dataclasses.replace(
        dac, generator=dataclasses.replace(dac.generator, n_envs=n_envs, learning_starts=1000,
                                           gradient_steps=gradient_steps, policy_hidden=net),
        discriminator=dataclasses.replace(dac.discriminator, hidden=net, terminal="end"))
    marks: list[tuple[int, float]] = []
    train_dac(env.make, states[:-16], states[16:], None, cfg, 1000 + steps, seed=0,
              progress=lambda n, _info: marks.append((n, time.perf_counter())))
    (n0, t0), (n1, t1) = marks[0], marks[-1]
    return (n1 - n0) / (t1 - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", default="hopper")
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--only", choices=["sac", "dac"], default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false "
                                       "intra_op_parallelism_threads=1")
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    params = compose([f"scenario={args.scenario}"])
    have_sbx = importlib.util.find_spec("sbx") is not None
    rows = []
    for library, n_envs, grad, net in ARMS:
        if (library == "sbx" and not have_sbx) or args.only == "dac":
            continue
        env_rate, update_rate = rate(library, params, n_envs, grad, net, args.steps)
        rows.append({"library": library, "n_envs": n_envs, "gradient_steps": grad,
                     "UTD": round(grad / n_envs, 3), "net": "x".join(map(str, net)),
                     "env steps/s": round(env_rate), "updates/s": round(update_rate)})
        print(rows[-1], flush=True)
    for n_envs, grad, net in ([] if args.only == "sac" else DAC_ARMS):
        rows.append({"library": "oodil DAC (SB3 SAC)", "n_envs": n_envs,
                     "gradient_steps": grad, "UTD": round(grad / n_envs, 3),
                     "net": "x".join(map(str, net)),
                     "env steps/s": round(dac_rate(params, n_envs, grad, net, args.steps)),
                     "updates/s": None})
        print(rows[-1], flush=True)
    print(f"{args.scenario} target, one core, SAC batch 256, {args.steps} learning env steps "
          f"per arm")
    print(format_table(rows))


if __name__ == "__main__":
    main()
