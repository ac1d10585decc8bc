# @package _global_
# The paper's Driving setting (§5.2): rule-based demonstrators, a few minutes on 2 cores.
defaults:
  - _self_
  - /driving_pool: mixed  # the demonstration sources: conf/driving_pool/<name>.yaml (paper:
                          # the paper's pool)
  - /driving_budget: half_weights  # cluster, transfer and final budgets: conf/driving_budget/
                                   # (full: the replicated one; quick: a smoke run)

scenario: driving
source_names: ${oc.dict.keys:driving.sources}  # one experts@<name> stage per source

driving:
  target: {obstacles: [0.4, 0.25], speed: 1.0}
  max_episode_steps: 700 # time limit of the target env while training and evaluating

# Driving's GAIL recipe, chosen by time to quality (benchmarks/time_to_quality.py; how, in
# docs/protocol.md). The final GAIL: 128 cars x 32 steps per rollout, 8 discriminator steps.
gail: {n_envs: 128, n_steps: 32, batch_size: 1024, n_epochs: 5, learning_rate: 0.0006,
       disc_lr: 0.002, disc_updates: 8}
transfer:                # the per-cluster GAILs only: a discriminator that ranks quickly
  gail: {n_envs: 256, n_steps: 16, batch_size: 4096, n_epochs: 2, learning_rate: 0.001,
         disc_lr: 0.003}  # (transfer.steps: conf/driving_budget/)
  # the authors' transferability: each cluster's GAIL from its own start states, one input
  # scaling, sigmoid of the mean logit per trajectory (was Eq. 6 per transition; chosen on
  # the validation pools, docs/protocol.md#the-weights-on-driving-issue-15)
  score: trajectory_logit
  starts: own
  scaling: pool
