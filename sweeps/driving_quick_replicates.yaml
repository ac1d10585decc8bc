# oodil sweep sweeps/driving_quick_replicates.yaml -o results/sweeps/driving_quick_replicates --executor local --workers 2
# Issue 4/5, item 2: the quick budget (conf/driving_budget/quick.yaml, frozen 2026-12-18 in
# docs/protocol.md) replicated on fresh seeds (301-310; 101-103 chose it, 201-210 are the full
# budget's replicates). Its replicates showed `oracle` no better than `naive_gail`, so it is a
# smoke run, not the default. Resumable.
scenario: driving
compositions:
  mixed_quick: [driving_pool=mixed, driving_budget=quick]
methods: [ours, naive_gail, oracle]
seeds: [301, 302, 303, 304, 305, 306, 307, 308, 309, 310]
overrides: []
