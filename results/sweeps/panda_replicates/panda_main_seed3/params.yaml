seed: 3
methods:
- ours
- naive_gail
- fmdp
- oracle
n_workers: 2
executor:
  kind: local
  address: null
  cpus_per_job: 1
demos:
  path: null
  fraction: 0.1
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
cluster:
  method: contrastive
  n_clusters: 10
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
  n_envs: 16
  n_steps: 256
  batch_size: 1024
  n_epochs: 5
  learning_rate: 0.0003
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
  terminal: bootstrap
  disc_hidden:
  - 64
  - 64
  disc_lr: 0.001
  disc_updates: 2
  disc_batch: 1024
  disc_grad_penalty: 0.0
transfer:
  steps: 300000
  gail: {}
  score: transition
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
  steps: 1000000
  seeds:
  - 3
  eval_every: 100000
  eval_episodes: 10
  eval_seed: 5000
  select: least_distinguishable
  checkpoint_every: 100000
  holdout: 0.1
evaluate:
  episodes: 50
  seed: 10000
finetune:
  path: null
  method: ours
  steps: 300000
  adapt: false
  new_clusters: 2
scenario: panda
source_names:
- joint_1
- joint_4
- joint_6
panda:
  target:
    disabled:
    - 1
    - 3
  sources:
    joint_1:
      disabled:
      - 1
      rule: straight
      steps: 1000000
    joint_4:
      disabled:
      - 4
      rule: straight
      steps: 100000
      held:
        '4': -1.6
    joint_6:
      disabled:
      - 6
      rule: right
      steps: 1000000
  max_episode_steps: 200
