# oodil sweep sweeps/hopper_table2.yaml -o data/sweep/hopper   (README: Scaling out)
# Two compositions of the paper's Table 2 (trajectories per source: gravity 15, 9.8, 2, 1) for
# ours, naive_gail and fmdp, 2 seeds each: 12 runs of about 1 h of one core each. The experts
# are trained once (dvc repro -s experts, with params scenario=hopper) and reused by every run.
scenario: hopper
compositions:
  "1:1:1:1": [hopper.trajectories.gravity_2=10, hopper.trajectories.gravity_1=10]
  "1:1:25:25": []
methods: [ours, naive_gail, fmdp]
seeds: [2, 3]                    # 0 and 1 chose settings (docs/protocol.md): fresh seeds only
overrides: [transfer.steps=1000000, imitate.eval_every=250000]
experts: data/models/experts
