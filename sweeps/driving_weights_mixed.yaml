# oodil sweep sweeps/driving_weights_mixed.yaml -o results/sweeps/driving_weights_mixed --executor local --workers 2
# Issue 1/5's replicates on the second Driving pool: 10 whole-pipeline replicates on fresh
# seeds (201-210; 101-103 were the validation pools of the weights, docs/protocol.md, and 1-5
# the replicates before the change) of ours (the authors' transferability, frozen 2026-12-17),
# the K = 1 ablation, naive_gail and oracle. Resumable.
scenario: driving
compositions:
  mixed: [driving_pool=mixed, driving_budget=full]
methods: [ours, naive_gail, ours_no_cluster, oracle]
seeds: [201, 202, 203, 204, 205, 206, 207, 208, 209, 210]
overrides: []
