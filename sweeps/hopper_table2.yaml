# oodil sweep sweeps/hopper_table2.yaml -o results/sweeps/hopper_table2   (README: Scaling out)
# Superseded by hopper_table2_full.yaml (the scenario's own 3M final steps); kept as the record of
# the 1M-final-step grid that ran (results/sweeps/hopper_table2).
# The paper's Table 2 at its two most imbalanced compositions (trajectories per source: gravity
# 15, 9.8, 2, 1): 3 whole-pipeline replicates each of ours and naive_gail, every method 1M
# final GAIL steps, 1M steps per cluster (a tenth of the authors' ~1e7 each). fmdp and oracle
# on the same pools: hopper_table2_baselines.yaml. Settings frozen by docs/protocol.md before these runs;
# seeds 0 and 1 chose them, so the replicates use 2-4. The experts are trained once (scenario
# hopper, seed 0), committed in experts/hopper (experts/README.md) and reused by every run.
scenario: hopper
compositions:
  "1:1:25:25": []
  "1:1:50:50": [hopper.trajectories.gravity_2=500, hopper.trajectories.gravity_1=500]
methods: [ours, naive_gail]
seeds: [2, 3, 4]
overrides: [transfer.steps=1000000, imitate.steps=1000000, imitate.eval_every=250000]
experts: experts/hopper
