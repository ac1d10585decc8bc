# @package _global_
# The paper's HalfCheetah setting (§5.1): the gears of the front and back leg actuators are
# scaled by (γf, γb).
scenario: halfcheetah
source_names: ${oc.dict.keys:halfcheetah.sources}

halfcheetah:
  target: {leg_force: [1.0, 1.0]}
  sources:               # the paper's 100/100/250/250 trajectories
    leg_force_1_0.9: {leg_force: [1.0, 0.9], demos: 100}
    leg_force_0.9_1: {leg_force: [0.9, 1.0], demos: 100}
    leg_force_1_0.05: {leg_force: [1.0, 0.05], demos: 250}
    leg_force_0.05_1: {leg_force: [0.05, 1.0], demos: 250}
  demo_steps: 1000
  include_x: false
  max_episode_steps: 1000

demos: {fraction: 1.0}
experts: {steps: 2000000}
cluster: {n_clusters: 5, sub_length: 20}
gail: {n_envs: 16, n_steps: 256, batch_size: 512, n_epochs: 10, normalise_obs: true,
       log_std_init: -0.5, policy_hidden: [64, 64]}
transfer: {steps: 1000000}
imitate: {steps: 3000000, seeds: [0, 1], eval_every: 250000, eval_episodes: 5}
evaluate: {episodes: 20}
