# oodil sweep sweeps/hopper_table2_frozen.yaml -o results/sweeps/hopper_table2_frozen --executor local --workers 2
# The paper's Table 2 under issue 1/4's frozen imitator (docs/protocol.md, "The imitator"):
# conf/scenario/hopper.yaml as it stands, 1M steps per cluster, 3M final steps for every
# method, `imitate.select: closest_length` with a checkpoint every 187,500 steps, the experts
# that run 1000 steps (experts/hopper, gravity 9.8 replaced 2026-12-23). Its three
# compositions (trajectories per source: gravity 15, 9.8, 2, 1), 5 whole-pipeline replicates
# each of ours, naive_gail, fmdp and oracle. Fresh seeds: 0 and 1 chose settings, 2-4 ran the
# 1M grid and 5-7 the full grid (hopper_table2*.yaml, kept as the record of those runs).
# Frozen 2026-12-24 before its first run. Longest first: two runs side by side take the
# compositions in this order. On 2026-12-25 closest_length's reference changed (each
# trajectory weighed by its mean weight squared; docs/protocol.md): the ours and fmdp runs
# made before it are in results/sweeps/hopper_table2_frozen_first_reference/, and run again.
scenario: hopper
compositions:
  "1:1:50:50": [hopper.trajectories.gravity_2=500, hopper.trajectories.gravity_1=500]
  "1:1:25:25": []
  "1:1:1:1": [hopper.trajectories.gravity_2=10, hopper.trajectories.gravity_1=10]
methods: [ours, naive_gail, fmdp, oracle]
seeds: [8, 9, 10, 11, 12]
experts: experts/hopper
# One run per method (the same pool and clusters, redrawn from the seed): the grid is ~13 h of
# a 2-core machine, several sessions; a seed's four runs come one after another, so each
# finished seed is a whole replicate (docs/protocol.md).
split_methods: true
