# oodil sweep sweeps/walker2d_table3_frozen.yaml -o results/sweeps/walker2d_table3_frozen --executor local --workers 2
# The paper's Table 3 at 1:2:2:2 (foot friction 24.8, 9.9, 3.9, 1.1; target 19.9) under issue
# 1/4's frozen imitator (docs/protocol.md, "The imitator"): conf/scenario/walker2d.yaml as it
# stands, 1M steps per cluster, 3M final, `imitate.select: closest_states` with a checkpoint
# every 187,500 steps, the experts that run 1000 steps (experts/walker2d, 9.9 and 24.8
# replaced 2026-12-24). 5 whole-pipeline replicates of ours, naive_gail, fmdp and oracle.
# Fresh seeds: 0 and 1 chose settings, 2-4 ran walker2d_table3.yaml (kept as that record).
# Frozen 2026-12-24 before its first run.
scenario: walker2d
compositions: {"1:2:2:2": []}
methods: [ours, naive_gail, fmdp, oracle]
seeds: [5, 6, 7, 8, 9]
experts: experts/walker2d
# One run per method (the same pool and clusters, redrawn from the seed): a whole replicate
# is 2-4 h of a 2-core machine, more than a session holds; a seed's four runs come one after
# another, so each finished seed is a whole replicate (docs/protocol.md).
split_methods: true
