# @package _global_
# A HalfCheetah variant where infeasibility is physical (not the paper's): the target (1, 1) and
# the paper's two slightly weaker sources, but the two non-transferable sources have one leg 3x
# stronger than the target's, so their gaits need torques beyond its limits: from their
# demonstrated states no in-limit command of the target reaches the next one
# (`python benchmarks/halfcheetah_replay.py` prints the tracking error per source). The
# paper's (1, 0.05) / (0.05, 1) sources are weaker, so the target can replay them and their
# labels are a convention there (conf/scenario/halfcheetah.yaml, kept as the paper has it).
# Everything else as halfcheetah.yaml.
scenario: halfcheetah
source_names: ${oc.dict.keys:halfcheetah.sources}

halfcheetah:
  variant: feasible
  target: {leg_force: [1.0, 1.0]}
  sources:               # transferable stated from the replay, not from the distance rule
    leg_force_1_0p9: {leg_force: [1.0, 0.9], transferable: true,
                      expert: {target_kl: 0.04}}  # as halfcheetah.yaml's
    leg_force_0p9_1: {leg_force: [0.9, 1.0], transferable: true}
    leg_force_1_3: {leg_force: [1.0, 3.0], max_pitch: 1.5708, transferable: false}
    leg_force_3_1: {leg_force: [3.0, 1.0], max_pitch: 1.5708, transferable: false,
                    expert: {steps: 2000000}}  # the retry rule's pick (experts/README.md)
                         # a strong-legged cheetah whose torso tips past vertical has fallen:
                         # its episodes end there, in training, evaluation and demos (without
                         # it their experts somersaulted: experts/README.md)
  trajectories: {leg_force_1_0p9: 100, leg_force_0p9_1: 100, leg_force_1_3: 250,
                 leg_force_3_1: 250}  # the paper's 2:2:5:5
  demo_steps: 1000
  include_x: false
  max_episode_steps: 1000

demos: {fraction: 1.0}
experts: {steps: 1000000}
cluster: {n_clusters: 5, sub_length: 20}
gail: {n_envs: 16, n_steps: 256, batch_size: 512, n_epochs: 10, normalise_obs: true,
       log_std_init: -0.5, policy_hidden: [256, 256], gamma: 0.995, gae_lambda: 0.98,
       disc_updates: 2}  # Hopper's measured recipe, carried over (not tuned here)
transfer: {steps: 1000000, score: trajectory}  # Hopper's, carried over (not measured here)
imitate: {steps: 3000000, seeds: [0, 1], eval_every: 250000, eval_episodes: 5}
evaluate: {episodes: 20}
