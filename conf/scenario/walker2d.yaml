# @package _global_
# The paper's Walker2d setting (§5.1): foot friction changes (the stock model has 1.9; the
# paper's values are used as they are).
scenario: walker2d
source_names: ${oc.dict.keys:walker2d.sources}

walker2d:
  target: {foot_friction: 19.9}
  sources:               # by name ('p' for the decimal point); experts@<name> depends on its
                         # entry only
    foot_friction_24p8: {foot_friction: 24.8,  # under gamma 0.99 it fell at 1M and 2M;
                         expert: {seed: 1, gamma: 0.995, keep_best_every: 100000}}  # runs 1000
    foot_friction_9p9: {foot_friction: 9.9,  # under gamma 0.99 it fell (835 steps, 2M)
                        expert: {seed: 1, gamma: 0.995, keep_best_every: 100000,
                                 keep_best_episodes: 30}}  # judged on 10 episodes, the best
                         # fell on fresh seeds; on 30 it runs 1000 (docs/experiments/experts.md)
    foot_friction_3p9: {foot_friction: 3.9}
    foot_friction_1p1: {foot_friction: 1.1}
  trajectories: {foot_friction_24p8: 25, foot_friction_9p9: 50, foot_friction_3p9: 50,
                 foot_friction_1p1: 50}  # the paper's
  demo_steps: 1000
  include_x: false
  max_episode_steps: 1000

demos: {fraction: 1.0}
experts: {steps: 1000000}  # own dynamics, 10 episodes, before 2026-12-18 (thread count not on
                           # record): 24.8 4,102 ± 110 (seed 1); 9.9 2,379 ± 720; 3.9 4,778 ±
                           # 1,044; 1.1 4,123 ± 174; one thread trains others (experts/README.md)
cluster: {n_clusters: 5, sub_length: 20}
gail: {n_envs: 16, n_steps: 256, batch_size: 512, n_epochs: 10, normalise_obs: true,
       log_std_init: -0.5, policy_hidden: [256, 256], gamma: 0.995, gae_lambda: 0.98,
       disc_updates: 2}  # Hopper's measured recipe, carried over (not tuned here)
transfer: {steps: 1000000, score: trajectory}  # Hopper's, carried over (not measured here)
imitate: {steps: 3000000, seeds: [0, 1], eval_every: 250000, eval_episodes: 5,
          select: closest_states, checkpoint_every: 187500}  # frozen 2026-12-24 on the
                         # validation pool: `oracle` kept 0.83-0.87 of the experts on 4 of 4
                         # seeds (target 0.9 missed), std 0.014 (docs/protocol.md)
evaluate: {episodes: 20}
