# @package _global_
# The paper's Hopper setting (§5.1): gravity changes; TRPO experts per source; 1000-step demos.
# Budgets: 1M env steps per cluster and 3M for the final policy (the authors' code: ~1e7 each).
scenario: hopper
source_names: ${oc.dict.keys:hopper.sources}

hopper:
  target: {gravity: 12.0}
  sources:               # each source's dynamics, by name ('p' for the decimal point: DVC
                         # reads '.' in a params key as a level); experts@<name> depends on
                         # its entry only; `expert: {seed: .., <experts setting>: ..}` gives
                         # a source's expert its own seed or TRPO settings
    gravity_15: {gravity: 15.0}
    gravity_9p8: {gravity: 9.8, expert: {seed: 1, gamma: 0.995}}  # under gamma 0.99 every
                         # seed's expert fell (350-700 steps); 0.995 runs 1000 steps at 3,434
                         # (docs/experiments/experts.md)
    gravity_2: {gravity: 2.0}
    gravity_1: {gravity: 1.0}
  trajectories: {gravity_15: 10, gravity_9p8: 10, gravity_2: 250, gravity_1: 250}  # the paper's
  demo_steps: 1000       # interaction steps per demonstration (the paper)
  include_x: false       # put the torso's x-position in obs (the authors' code does)
  max_episode_steps: 1000

demos: {fraction: 1.0}
cluster: {n_clusters: 5, sub_length: 20}
gail: {n_envs: 32, n_steps: 128, batch_size: 1024, n_epochs: 4, normalise_obs: true,
       log_std_init: -0.5, policy_hidden: [256, 256], gamma: 0.995, gae_lambda: 0.98,
       disc_updates: 2}  # 2 discriminator steps per 4,096-step rollout
                         # (experiments/gail_recipe.py); 32 x 128 steps and 4 epochs of
                         # minibatch 1024 for GAIL at >= 0.6 of the raw env's speed
                         # (docs/benchmarks.md#mujoco-throughput-hopper)
transfer: {steps: 1000000, score: trajectory}  # per trajectory: on a validation pool
                         # (seed 1) the transferable transitions get 72 % of the sampling mass,
                         # not 22 %, and the final return is 3383, not 1989 (docs/protocol.md)
imitate: {steps: 3000000, seeds: [0, 1], eval_every: 250000, eval_episodes: 5,
          select: closest_length, checkpoint_every: 187500}  # frozen 2026-12-24 on the
                         # validation pool: `oracle` kept 0.93-0.98 of the experts on 4 of 4
                         # seeds, std 0.017 (docs/protocol.md, "The imitator")
evaluate: {episodes: 20}
