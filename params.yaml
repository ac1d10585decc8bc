seed: 0
methods:
- ours
- naive_gail
- oracle
n_workers: auto
executor:
  kind: local
  address: null
  cpus_per_job: 1
demos:
  path: null
  fraction: 0.04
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
  n_clusters: 10
  sub_length: 15
  stride: 1
  hidden: 128
  batch_size: 128
  lr: 0.01
  lam: 0.01
  temperature: 0.5
  pretrain_iters: 200
  joint_iters: 300
  batch_sampling: length
  centre_init: kmeans++
  init_max_windows: 5000
  kmeans_max_windows: 20000
  far_quantile: 0.99
gail:
  n_envs: 128
  n_steps: 32
  batch_size: 1024
  n_epochs: 5
  learning_rate: 0.0006
  anneal_lr: true
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  log_std_init: -1.0
  policy_hidden:
  - 64
  - 64
  normalise_obs: false
  normalise_reward: true
  reward: positive
  reward_clip: 10.0
  terminal: end
  disc_hidden:
  - 64
  - 64
  disc_lr: 0.002
  disc_updates: 8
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
  steps: 300000
  algorithm: ppo_gail
  gail:
    n_envs: 256
    n_steps: 16
    batch_size: 4096
    n_epochs: 2
    learning_rate: 0.001
    disc_lr: 0.003
  score: trajectory_logit
  starts: own
  scaling: pool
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
  steps: 786432
  algorithm: ppo_gail
  seeds:
  - 0
  eval_every: 131072
  eval_episodes: 30
  eval_seed: 5000
  select: last
  checkpoint_every: 0
  holdout: 0.1
evaluate:
  episodes: 100
  seed: 10000
finetune:
  path: null
  method: ours
  steps: 300000
  adapt: false
  new_clusters: 2
scenario: driving
source_names:
- obstacles_0p1_0p5_speed_1
- obstacles_0p5_0p25_speed_1
- obstacles_0p25_0p25_speed_5
driving:
  target:
    obstacles:
    - 0.4
    - 0.25
    speed: 1.0
  max_episode_steps: 700
  sources:
    obstacles_0p1_0p5_speed_1:
      obstacles:
      - 0.1
      - 0.5
      speed: 1.0
      steps: 2500000
      controller: pursuit
      noise: 0.2
    obstacles_0p5_0p25_speed_1:
      obstacles:
      - 0.5
      - 0.25
      speed: 1.0
      steps: 500000
    obstacles_0p25_0p25_speed_5:
      obstacles:
      - 0.25
      - 0.25
      speed: 5.0
      steps: 1000000
      noise: 0.05
