# oodil sweep sweeps/driving_replicates.yaml -o data/sweep/driving_replicates
# The paper's Driving comparison as 10 whole-pipeline replicates (seeds 1-10; seed 0's pool was
# the validation pool of the GAIL recipe, docs/protocol.md) at the default budgets: one run per
# seed holds every method, so all methods of a replicate share its pool and clusters.
scenario: driving
compositions:
  paper: [driving_pool=paper, driving_budget=full]
methods: [ours, naive_gail, ours_no_cluster, kmeans, id_random, id_gail, fmdp, fmdp_oracle,
          oracle]
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
overrides: []
