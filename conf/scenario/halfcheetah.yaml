# @package _global_
# The paper's HalfCheetah setting (§5.1): the gears of the front and back leg actuators are
# scaled by (γf, γb).
scenario: halfcheetah
source_names: ${oc.dict.keys:halfcheetah.sources}

halfcheetah:
  target: {leg_force: [1.0, 1.0]}
  sources:               # by name ('p' for the decimal point); experts@<name> depends on its
                         # entry only
    leg_force_1_0p9: {leg_force: [1.0, 0.9], expert: {target_kl: 0.04}}  # rl-zoo's
                         # HalfCheetah TRPO recipe: under Hopper's (target_kl 0.01) seeds 0-2
                         # stalled at 1,740, 1,788, 532 on its own dynamics; 0.04 reached 4,222
    leg_force_0p9_1: {leg_force: [0.9, 1.0]}
    leg_force_1_0p05: {leg_force: [1.0, 0.05]}
    leg_force_0p05_1: {leg_force: [0.05, 1.0]}
  trajectories: {leg_force_1_0p9: 100, leg_force_0p9_1: 100, leg_force_1_0p05: 250,
                 leg_force_0p05_1: 250}  # the paper's
  demo_steps: 1000
  include_x: false
  max_episode_steps: 1000

demos: {fraction: 1.0}
experts: {steps: 1000000}  # own dynamics, 10 episodes: experts/README.md
cluster: {n_clusters: 5, sub_length: 20}
gail: {n_envs: 16, n_steps: 256, batch_size: 512, n_epochs: 10, normalise_obs: true,
       log_std_init: -0.5, policy_hidden: [256, 256], gamma: 0.995, gae_lambda: 0.98,
       disc_updates: 2}  # Hopper's measured recipe, carried over (not tuned here)
transfer: {steps: 1000000, score: trajectory}  # Hopper's, carried over (not measured here)
imitate: {steps: 3000000, seeds: [0, 1], eval_every: 250000, eval_episodes: 5,
          select: last}  # frozen 2026-12-24 on the validation pool: `oracle`'s last policies
                         # 0.98 / 0.88 / 0.85 of the experts (target 0.95 missed), closest_states
                         # 0.85-0.87 (docs/protocol.md)
evaluate: {episodes: 20}
