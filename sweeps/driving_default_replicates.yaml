# oodil sweep sweeps/driving_default_replicates.yaml -o results/sweeps/driving_default_replicates --executor local --workers 2
# Issue 4/5, item 2: the default run's settings (the mixed pool at conf/driving_budget/
# half_weights.yaml, frozen 2026-12-18 in docs/protocol.md before the first run) replicated on
# fresh seeds 311-320 (101-103 were the validation pools, 201-210 the full budget's
# replicates, 301-310 the quick budget's). `make run` is seed 0 of this setting. Resumable.
scenario: driving
compositions:
  mixed_half_weights: [driving_pool=mixed, driving_budget=half_weights]
methods: [ours, naive_gail, oracle]
seeds: [311, 312, 313, 314, 315, 316, 317, 318, 319, 320]
overrides: []
