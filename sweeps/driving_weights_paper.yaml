# oodil sweep sweeps/driving_weights_paper.yaml -o results/sweeps/driving_weights_paper --executor local --workers 2
# Issue 1/5's replicates on the paper's Driving pool: 10 whole-pipeline replicates on fresh
# seeds (201-210; 0, 101 and 102 were the validation pools of the weights, docs/protocol.md,
# and 1-10 the replicates before the change) of ours (the authors' transferability, frozen
# 2026-12-17), the K = 1 ablation, naive_gail and oracle. Resumable.
scenario: driving
compositions:
  paper: [driving_pool=paper, driving_budget=full]
methods: [ours, naive_gail, ours_no_cluster, oracle]
seeds: [201, 202, 203, 204, 205, 206, 207, 208, 209, 210]
overrides: []
