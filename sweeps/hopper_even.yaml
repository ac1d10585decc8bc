# oodil sweep sweeps/hopper_even.yaml -o results/sweeps/hopper_even
# Table 2's even composition 1:1:1:1 (10 trajectories per source), at hopper_table2.yaml's
# budgets, methods and seeds.
scenario: hopper
compositions:
  "1:1:1:1": [hopper.trajectories.gravity_2=10, hopper.trajectories.gravity_1=10]
methods: [ours, naive_gail, fmdp, oracle]
seeds: [2, 3, 4]
overrides: [transfer.steps=1000000, imitate.steps=1000000, imitate.eval_every=250000]
experts: experts/hopper
