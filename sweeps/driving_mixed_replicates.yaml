# oodil sweep sweeps/driving_mixed_replicates.yaml -o data/sweep/driving_mixed_replicates
# The second Driving pool (conf/driving_pool/mixed.yaml: one source splits its own paths between
# drivable and not; uniform weights imitate mostly paths that crash) as 5 whole-pipeline
# replicates at the default budgets, every method on each pool. The pool was designed on pool
# seed 101 (naive_gail against oracle, docs/protocol.md); the replicates use seeds 1-5.
scenario: driving
compositions:
  mixed: [driving_pool=mixed, driving_budget=full]
methods: [ours, naive_gail, ours_no_cluster, kmeans, id_random, id_gail, fmdp, fmdp_oracle,
          oracle]
seeds: [1, 2, 3, 4, 5]
overrides: []
