"""How far SB3's PPO update is from the bare math of the same update (issue 1/6).

    python experiments/ppo_update_floor.py [--obs 8] [--act 2] [--hidden 64] [--batch 1024]

Builds SB3's ``PPO("MlpPolicy")`` (separate pi and vf MLPs, tanh, a state-independent
log std) on a dummy env of the given sizes, fills one rollout buffer, and times:

* ``PPO.train()`` per minibatch (SB3: buffer sampling, distribution objects, logging);
* the same update written out on the same modules: Gaussian log-prob, clipped surrogate,
  value loss, backward, grad-norm clip 0.5, Adam.

The ratio bounds what replacing SB3's update could buy: if it is near 1, the update's cost is
its gradient math, and only less math (fewer epochs, smaller nets, fewer samples) cuts it.
One torch thread, as each pipeline job runs.
"""

from __future__ import annotations

import argparse
import math
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

from oodil.runtime.progress import silence_sb3


def dummy_env(obs_dim: int, act_dim: int) -> type[gym.Env]:
    class Dummy(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (obs_dim,), np.float32)
        action_space = gym.spaces.Box(-1, 1, (act_dim,), np.float32)

        def reset(self, seed=None, options=None):
            super().reset(seed=seed)
            return np.zeros(obs_dim, np.float32), {}

        def step(self, action):
            return (self.np_random.standard_normal(obs_dim).astype(np.float32), 0.0, False,
                    False, {})
    return Dummy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--obs", type=int, default=8)
    parser.add_argument("--act", type=int, default=2)
    parser.add_argument("--hidden", type=int, default=64)
    parser.add_argument("--batch", type=int, default=1024)
    parser.add_argument("--rollout", type=int, default=4096)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(0)

    n_envs = 32
    venv = make_vec_env(dummy_env(args.obs, args.act), n_envs=n_envs, seed=0)
    model = silence_sb3(PPO("MlpPolicy", venv, n_steps=args.rollout // n_envs,
                            batch_size=args.batch, n_epochs=5, device="cpu", seed=0,
                            policy_kwargs={"net_arch": [args.hidden] * 2,
                                           "log_std_init": -1.0}))
    model.learn(args.rollout)  # one rollout and one train(): the buffer is full
    minibatches = args.rollout // args.batch * model.n_epochs
    began = time.perf_counter()
    for _ in range(args.repeats):
        model.train()
    sb3 = (time.perf_counter() - began) / (args.repeats * minibatches)

    policy = model.policy
    data = next(iter(model.rollout_buffer.get(args.batch)))
    params = list(policy.parameters())
    optimiser = torch.optim.Adam(params, 3e-4)

    def bare_step() -> None:
        obs, act = data.observations, data.actions
        mean = policy.action_net(policy.mlp_extractor.policy_net(obs))
        value = policy.value_net(policy.mlp_extractor.value_net(obs)).flatten()
        log_std = policy.log_std
        log_prob = (-((act - mean) ** 2) / (2 * torch.exp(2 * log_std)) - log_std
                    - 0.5 * math.log(2 * math.pi)).sum(-1)
        adv = (data.advantages - data.advantages.mean()) / (data.advantages.std() + 1e-8)
        ratio = torch.exp(log_prob - data.old_log_prob)
        surrogate = -torch.min(adv * ratio, adv * ratio.clamp(0.8, 1.2)).mean()
        loss = surrogate + 0.5 * ((data.returns - value) ** 2).mean()
        optimiser.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, 0.5)
        optimiser.step()

    for _ in range(20):
        bare_step()
    steps = args.repeats * minibatches
    began = time.perf_counter()
    for _ in range(steps):
        bare_step()
    bare = (time.perf_counter() - began) / steps
    print(f"obs {args.obs}, act {args.act}, {args.hidden}-{args.hidden}, minibatch "
          f"{args.batch}: SB3 PPO.train() {sb3 * 1e3:.2f} ms per minibatch, the same update "
          f"bare {bare * 1e3:.2f} ms, SB3 / bare {sb3 / bare:.2f}")


if __name__ == "__main__":
    main()
