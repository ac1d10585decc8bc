# oodil sweep sweeps/hopper_table2_full.yaml -o results/sweeps/hopper_table2_full --workers 2
# The paper's Table 2 at the scenario's own budget (conf/scenario/hopper.yaml: 1M steps per
# cluster, 3M final steps for every method, the last policy kept), its three compositions
# (trajectories per source: gravity 15, 9.8, 2, 1), 3 whole-pipeline replicates each of ours,
# naive_gail, fmdp and oracle. Frozen in docs/protocol.md (2026-12-18) before its first run;
# seeds 0 and 1 chose settings and 2-4 ran the 1M grid (hopper_table2.yaml), so these are 5-7.
# Longest first: two runs side by side take the compositions in this order. The experts are
# trained once (scenario hopper, seed 0), committed in experts/hopper and reused by every run.
scenario: hopper
compositions:
  "1:1:50:50": [hopper.trajectories.gravity_2=500, hopper.trajectories.gravity_1=500]
  "1:1:25:25": []
  "1:1:1:1": [hopper.trajectories.gravity_2=10, hopper.trajectories.gravity_1=10]
methods: [ours, naive_gail, fmdp, oracle]
seeds: [5, 6, 7]
experts: experts/hopper
