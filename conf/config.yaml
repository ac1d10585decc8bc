# oodil's settings, composed by Hydra into params.yaml (which DVC reads; do not edit it by
# hand when you use `dvc exp run`, it is written anew from this folder).
#   dvc exp run                          the default: the small Driving scenario
#   dvc exp run -S scenario=hopper       a scenario of the paper (conf/scenario/<name>.yaml)
#   dvc exp run -S transfer.steps=2e5    any setting, here or in the scenario's file
# A scenario's file overrides the common settings below; -S overrides both. The paper's own
# settings are noted beside ours.

defaults:
  - _self_
  - scenario: driving

seed: 0                  # seeds demonstration generation, clustering and the transfer GAILs
methods: [ours, naive_gail, oracle]  # compared by imitate and evaluate (oracle: the upper bound); all:
                         # ours, naive_gail, ours_no_cluster, kmeans, id_random, id_gail, fmdp,
                         # and the upper bounds no user has: fmdp_oracle, oracle
n_workers: auto          # parallel training jobs (auto = one per core)
executor:                # where the independent jobs (clusters, baseline groups, seeds) run
  kind: local            # local: a process pool of n_workers | ray: Ray tasks (pip install '.[ray]')
  address: null          # ray: an existing cluster to join ("auto", "ray://head:10001");
                         # null starts a local Ray with n_workers CPUs
  cpus_per_job: 1        # ray: CPUs (and torch threads) each job reserves

demos:
  path: null             # a Parquet file of your own demonstrations (traj_id, t, obs at least);
                         # null = generate the scenario's rule-based demonstrations
  fraction: 0.04         # share of the paper's demonstration amounts to generate (paper: 1.0)

experts:                 # one demonstrator per source (stage experts@<source>)
  steps: 1000000         # TRPO steps on the source's own dynamics (MuJoCo; the paper: TRPO)
  n_envs: 2              # the rest: rl-zoo's TRPO settings for Hopper
  n_steps: 1024
  batch_size: 128
  learning_rate: 0.001
  gamma: 0.99
  gae_lambda: 0.95
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  target_kl: 0.01
  policy_hidden: [64, 64]
  eval_episodes: 10      # episodes on the source's own dynamics, reported in experts.json
  keep_best_every: 0     # > 0: a checkpoint every this many steps, judged on the source's own
                         # dynamics (episodes to the time limit, then return); the best is kept
  keep_best_episodes: 10 # judging episodes per checkpoint (seeds 20000+), with keep_best_every

cluster:                 # sequence-based contrastive clustering (§4.1, Appendix B)
  method: contrastive    # contrastive (paper) | kmeans (Appendix C.6) | none (w/o Cluster)
  n_clusters: 10         # K at initialisation (paper: Driving 10, MuJoCo 5, Panda 10)
  sub_length: 15         # states per sub-trajectory (paper: Driving 15, MuJoCo and Panda 20)
  stride: 1              # rows between a sub-trajectory's states (1 = contiguous; the authors'
                         # code uses the paper's length as this stride)
  hidden: 128            # LSTM hidden size (paper)
  batch_size: 128        # trajectories per batch, two sub-trajectories each (paper)
  lr: 0.01               # Adam learning rate (paper)
  lam: 0.01              # λ of the joint loss, Eq. 3 (paper)
  temperature: 0.5       # cosine similarities are divided by this (paper: 1, plain cosine)
  pretrain_iters: 200    # contrastive-only iterations before the centres exist (paper)
  joint_iters: 2000      # joint-loss iterations (paper)
  batch_sampling: length # length: trajectories drawn in proportion to their length (every
                         # state counts once); uniform: every trajectory alike (paper)
  centre_init: kmeans++  # kmeans++ on sub-trajectory representations | random (paper)
  init_max_windows: 5000 # sub-trajectories whose representations seed the centres
  kmeans_max_windows: 20000  # sub-trajectories given to k-means (method kmeans)
  far_quantile: 0.99     # a new trajectory farther from its centre than this quantile of the
                         # training distances is flagged "far"

gail:                    # weighted state-only GAIL: SB3 PPO + discriminator D(s, s')
  n_envs: 32             # cars stepped together (numpy-vectorised env)
  n_steps: 128           # steps per car and rollout
  batch_size: 1024
  n_epochs: 5
  learning_rate: 0.0003
  anneal_lr: true        # linear decay to 0 over training: a stable final policy
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  log_std_init: -1.0
  policy_hidden: [64, 64]
  normalise_obs: false   # the policy sees states standardised by the demonstrations' mean/std
  normalise_reward: true # PPO sees the GAIL reward scaled by its running return std
  reward: positive       # positive: -log D (>= 0) | logit: log(1 - D) - log D
  reward_clip: 10.0
  terminal: end          # end: a terminated episode's GAIL return stops there | bootstrap:
                         # every end counts as a time limit, so a task that ends at its goal
                         # does not teach the policy to stop short of it (oodil/adversarial/vec_env.py)
                         # | absorbing: an absorbing state after each end (after DAC, but one
                         # per end state); the discriminator learns what ending there is worth
                         # from the demonstrations shorter than the time limit
  disc_hidden: [64, 64]
  disc_lr: 0.001
  disc_updates: 16       # discriminator steps per rollout
  disc_batch: 1024       # demonstration and policy transitions per discriminator step
  disc_grad_penalty: 0.0 # weight of a gradient penalty on the discriminator (DAC uses 10)
  standardise_by: all    # what D's input (and, with normalise_obs, the policy's) is
                         # standardised by: all: every demonstration transition alike |
                         # weighted: the demonstrations as drawn ∝ weight (weight 0: nothing)

dac:                     # the off-policy imitator (imitate/transfer.algorithm: dac): SB3 SAC +
                         # D(s, s'), rewards relabelled from the current D (oodil/adversarial/dac.py)
  generator:
    n_envs: 4            # copies stepped together; each vector step is followed by
    gradient_steps: 1    # this many SAC updates: update-to-data ratio 1/4
    batch_size: 256
    buffer_size: 1000000
    learning_starts: 10000  # env steps of random actions first
    learning_rate: 0.0003
    gamma: 0.99
    tau: 0.005
    ent_coef: auto       # auto | auto_<init> | a number
    policy_hidden: [256, 256]
    normalise_obs: true  # actor and critics see states standardised by the demonstrations'
  discriminator:
    hidden: [256, 256]
    lr: 0.0003
    updates: 1           # discriminator steps per vector step
    batch: 256
    grad_penalty: 10.0   # DAC's gradient penalty
    reward: logit        # log(1 - D) - log D (DAC) | positive: -log D
    reward_clip: 10.0
    terminal: absorbing  # end | bootstrap | absorbing, as gail.terminal
    standardise_by: all  # all | weighted, as gail.standardise_by (and the generator's input
                         # with normalise_obs)

transfer:                # one GAIL per cluster in the target env (§4.2)
  steps: 600000          # env steps per cluster (the authors: 15000 x 2000 = 3e7)
  algorithm: ppo_gail    # the per-cluster imitator: ppo_gail (gail block) | dac (dac block)
  gail: {}               # gail settings for the per-cluster GAILs only (and the baselines'
                         # PPO), over the gail block; the final GAIL uses gail as it is
  score: transition      # how D_k becomes a weight (ours, ours_no_cluster, kmeans;
                         # oodil/weighting/transferability.py): transition: w = D_k(s, s'), Eq. 6 read
                         # literally | trajectory_logit: sigmoid of the mean logit over the
                         # trajectory, for each of its transitions (the authors' code) |
                         # trajectory: geometric mean of D_k | trajectory_mean: arithmetic mean
  starts: target         # target: each cluster's GAIL starts where the target does | own: at
                         # its own demonstrations' first sim_state (the authors' code)
  scaling: cluster       # cluster: each D_k standardises its input by its cluster's statistics
                         # | pool: by the whole pool's, one scaling for all (the authors' code)
  select: last           # the D_k read: last | least_distinguishable (that of the checkpoint
                         # whose rollouts a fresh classifier tells apart least well from the
                         # cluster's held-out demonstrations) | closest_length |
                         # closest_states | closest_ends (as imitate.select, on the cluster's
                         # demonstrations; the authors
  checkpoint_every: 0    # keep the best-true-return one, which needs the reward)
  holdout: 0.1

baselines:               # the feasibility baselines (id_*, fmdp*): each replays
                         # every demonstration in the target env from its start sim_state
  gamma: 0.99            # discount of the tracking distance along a demonstration
  fail_distance: 3.0     # distance (demo std units) charged per step after an early end
  id_rollout_steps: 100000       # imitator transitions that train g(s, s' - s) -> a
  id_calibration_steps: 50000    # a separate rollout whose episodes calibrate the scores
  id_calibration_episodes: 200   # at most this many of those episodes
  id_n_envs: 64
  id_hidden: [256, 256]
  id_epochs: 20
  id_batch_size: 256
  id_learning_rate: 0.001
  fmdp_steps: 300000     # PPO steps of the f-MDP tracking policy per demonstrator group
                         # (PPO settings: the gail block); fmdp groups by the cluster stage's
                         # clusters, fmdp_oracle by the true `source`

imitate:                 # final GAIL with demonstrations sampled ∝ weight (Eqs. 7-8)
  steps: 1500000         # env steps per method and seed
  algorithm: ppo_gail    # the final imitator: ppo_gail (gail block) | dac (dac block)
  seeds: ['${seed}']     # a replicate is the whole pipeline under one seed: spread comes from
                         # replicates (oodil sweep, or dvc exp run -S seed=...), not from here
  eval_every: 150000     # learning-curve point every this many steps (true reward, plot only)
  eval_episodes: 30
  eval_seed: 5000
  select: last           # the policy kept: last | least_distinguishable (the checkpoint whose
                         # own rollouts a fresh classifier tells apart least well from held-out
                         # demonstrations) | closest_length (whose 10 deterministic episodes
                         # last as long as the demonstrations on average, each trajectory
                         # weighed by its mean weight squared) |
                         # closest_states (of those as long as theirs, within 1 %, whose 10
                         # visit states closest to theirs, per-dim 1-Wasserstein) |
                         # closest_ends (whose 10 end in states closest to where theirs end);
                         # no reward, no labels: oodil/adversarial/selection.py
  checkpoint_every: 0    # env steps between the checkpoints judged (select other than last)
  holdout: 0.1           # least_distinguishable: share of demonstration trajectories held out

evaluate:
  episodes: 100          # evaluation episodes per policy, deterministic actions
  seed: 10000            # the fixed evaluation seeds are seed + 10000 * (replicate seed) + i

finetune:                # extra demonstrations scored by the trained models, no retraining of
                         # cluster or transfer (Appendix C.5); then the final policies are
                         # fine-tuned on old + new demonstrations sampled ∝ weight
  path: null             # a Parquet file of new demonstrations; null = nothing to do
  method: ours           # whose clustering and discriminators score them (and whose policies)
  steps: 300000          # GAIL steps of fine-tuning per seed, from the imitate stage's policy
  adapt: false           # true: far trajectories (novel transitions) get up to new_clusters new
  new_clusters: 2        # clusters and a GAIL each at transfer's settings before fine-tuning
