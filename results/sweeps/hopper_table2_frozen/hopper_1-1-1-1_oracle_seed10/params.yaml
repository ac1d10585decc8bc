seed: 10
methods:
- oracle
n_workers: 1
executor:
  kind: local
  address: null
  cpus_per_job: 1
demos:
  path: null
  fraction: 1.0
experts:
  steps: 1000000
  n_envs: 2
  n_steps: 1024
  batch_size: 128
  learning_rate: 0.001
  gamma: 0.99
  gae_lambda: 0.95
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  target_kl: 0.01
  policy_hidden:
  - 64
  - 64
  eval_episodes: 10
  keep_best_every: 0
  keep_best_episodes: 10
cluster:
  method: contrastive
  n_clusters: 5
  sub_length: 20
  stride: 1
  hidden: 128
  batch_size: 128
  lr: 0.01
  lam: 0.01
  temperature: 0.5
  pretrain_iters: 200
  joint_iters: 2000
  batch_sampling: length
  centre_init: kmeans++
  init_max_windows: 5000
  kmeans_max_windows: 20000
  far_quantile: 0.99
gail:
  n_envs: 32
  n_steps: 128
  batch_size: 1024
  n_epochs: 4
  learning_rate: 0.0003
  anneal_lr: true
  gamma: 0.995
  gae_lambda: 0.98
  clip_range: 0.2
  ent_coef: 0.0
  log_std_init: -0.5
  policy_hidden:
  - 256
  - 256
  normalise_obs: true
  normalise_reward: true
  reward: positive
  reward_clip: 10.0
  terminal: end
  disc_hidden:
  - 64
  - 64
  disc_lr: 0.001
  disc_updates: 2
  disc_batch: 1024
  disc_grad_penalty: 0.0
  standardise_by: all
dac:
  generator:
    n_envs: 4
    gradient_steps: 1
    batch_size: 256
    buffer_size: 1000000
    learning_starts: 10000
    learning_rate: 0.0003
    gamma: 0.99
    tau: 0.005
    ent_coef: auto
    policy_hidden:
    - 256
    - 256
    normalise_obs: true
  discriminator:
    hidden:
    - 256
    - 256
    lr: 0.0003
    updates: 1
    batch: 256
    grad_penalty: 10.0
    reward: logit
    reward_clip: 10.0
    terminal: absorbing
    standardise_by: all
transfer:
  steps: 1000000
  algorithm: ppo_gail
  gail: {}
  score: trajectory
  starts: target
  scaling: cluster
  select: last
  checkpoint_every: 0
  holdout: 0.1
baselines:
  gamma: 0.99
  fail_distance: 3.0
  id_rollout_steps: 100000
  id_calibration_steps: 50000
  id_calibration_episodes: 200
  id_n_envs: 64
  id_hidden:
  - 256
  - 256
  id_epochs: 20
  id_batch_size: 256
  id_learning_rate: 0.001
  fmdp_steps: 300000
imitate:
  steps: 3000000
  algorithm: ppo_gail
  seeds:
  - 10
  eval_every: 250000
  eval_episodes: 5
  eval_seed: 5000
  select: closest_length
  checkpoint_every: 187500
  holdout: 0.1
evaluate:
  episodes: 20
  seed: 10000
finetune:
  path: null
  method: ours
  steps: 300000
  adapt: false
  new_clusters: 2
scenario: hopper
source_names:
- gravity_15
- gravity_9p8
- gravity_2
- gravity_1
hopper:
  target:
    gravity: 12.0
  sources:
    gravity_15:
      gravity: 15.0
    gravity_9p8:
      gravity: 9.8
      expert:
        seed: 1
        gamma: 0.995
    gravity_2:
      gravity: 2.0
    gravity_1:
      gravity: 1.0
  trajectories:
    gravity_15: 10
    gravity_9p8: 10
    gravity_2: 10
    gravity_1: 10
  demo_steps: 1000
  include_x: false
  max_episode_steps: 1000
