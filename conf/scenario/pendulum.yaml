# @package _global_
# scenario: gym with gymnasium's Pendulum-v1 as the target robot (gravity g = 10) and pendulums
# under other gravities as the demonstrators, each with its own SAC expert (rl-zoo's Pendulum
# settings). Ground truth, stated: a source is transferable when its g is within 10 % of the
# target's; elsewhere the swing-ups use a gravity the target's torque limit (2) cannot replace.
scenario: gym
source_names: ${oc.dict.keys:gym.sources}

gym:
  target: {id: Pendulum-v1, kwargs: {g: 10.0}}
  sources:               # id (default: the target's), kwargs, transferable, expert
    g_2: {kwargs: {g: 2.0}, transferable: false, expert: {algo: sac, steps: 20000, kwargs: {learning_rate: 0.001}}}
    g_5: {kwargs: {g: 5.0}, transferable: false, expert: {algo: sac, steps: 20000, kwargs: {learning_rate: 0.001}}}
    g_9p5: {kwargs: {g: 9.5}, transferable: true, expert: {algo: sac, steps: 20000, kwargs: {learning_rate: 0.001}}}
    g_10p5: {kwargs: {g: 10.5}, transferable: true, expert: {algo: sac, steps: 20000, kwargs: {learning_rate: 0.001}}}
    g_15: {kwargs: {g: 15.0}, transferable: false, expert: {algo: sac, steps: 20000, kwargs: {learning_rate: 0.001}}}
  trajectories: {g_2: 40, g_5: 40, g_9p5: 10, g_10p5: 10, g_15: 40}
  max_episode_steps: 200

demos: {fraction: 1.0}
cluster: {n_clusters: 5, sub_length: 20}
# rl-zoo's PPO settings for Pendulum-v1 (gamma 0.9, lr 1e-3, 10 epochs) and 2 discriminator steps
# per rollout, chosen on the validation pool seed 1 (experiments/gail_recipe.py, docs/protocol.md)
gail: {gamma: 0.9, learning_rate: 0.001, n_epochs: 10, disc_updates: 2}
transfer: {steps: 200000}
imitate: {steps: 1000000, seeds: [0], eval_every: 250000, eval_episodes: 10}
evaluate: {episodes: 20}
