# oodil sweep sweeps/driving_quick_validation.yaml -o results/sweeps/driving_quick_validation --executor local --workers 2
# Issue 4/5, items 2-3: which smaller budget the default run (<= 180 s, on the mixed pool) uses,
# chosen on the mixed pool's validation seeds (101-103, as for the weights in issue 1/5; the
# replicates of the chosen budget run on fresh seeds). Two candidates that both fit the time
# (docs/protocol.md says how the one was chosen). Resumable.
scenario: driving
compositions:
  quick_a: [driving_pool=mixed, cluster.joint_iters=300, transfer.steps=300000,
            imitate.steps=393216]
  quick_b: [driving_pool=mixed, cluster.joint_iters=200, transfer.steps=250000,
            imitate.steps=524288]
methods: [ours, naive_gail, oracle]
seeds: [101, 102, 103]
overrides: []
