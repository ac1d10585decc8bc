# oodil sweep sweeps/walker2d_table3.yaml -o results/sweeps/walker2d_table3
# The paper's Table 3 at 1:2:2:2 (foot friction 24.8, 9.9, 3.9, 1.1; target 19.9), at the
# scenario's defaults (1M steps per cluster, 3M final), 3 whole-pipeline replicates of ours,
# naive_gail, fmdp and oracle. Experts trained once (scenario walker2d, seed 0), committed in
# experts/walker2d (experts/README.md) and reused; seeds 0 and 1 are kept for choosing settings.
scenario: walker2d
compositions: {"1:2:2:2": []}
methods: [ours, naive_gail, fmdp, oracle]
seeds: [2, 3, 4]
experts: experts/walker2d
