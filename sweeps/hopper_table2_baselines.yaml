# oodil sweep sweeps/hopper_table2_baselines.yaml -o results/sweeps/hopper_table2_baselines
# fmdp (grouped by the cluster stage's clusters) and oracle on hopper_table2.yaml's pools: the
# same compositions, seeds and budgets, so each run redraws the same pool and clusters (same
# seed, byte-identical artifacts) and trains only these two methods' weights and policies.
scenario: hopper
compositions:
  "1:1:25:25": []
  "1:1:50:50": [hopper.trajectories.gravity_2=500, hopper.trajectories.gravity_1=500]
methods: [fmdp, oracle]
seeds: [2, 3, 4]
overrides: [transfer.steps=1000000, imitate.steps=1000000, imitate.eval_every=250000]
experts: experts/hopper
