# oodil sweep sweeps/walker2d_table3.yaml -o results/sweeps/walker2d_table3 --executor local --workers 2
# The paper's Table 3 at 1:2:2:2 (foot friction 24.8, 9.9, 3.9, 1.1; target 19.9), at the
# scenario's defaults (1M steps per cluster, 3M final), 3 whole-pipeline replicates of ours,
# naive_gail, fmdp and oracle. Experts trained once (scenario walker2d: seed 0, or the seed and
# steps of a source's `expert` block), committed in
# experts/walker2d (experts/README.md) and reused; seeds 0 and 1 are kept for choosing settings.
scenario: walker2d
compositions: {"1:2:2:2": []}
methods: [ours, naive_gail, fmdp, oracle]
seeds: [2, 3, 4]
experts: experts/walker2d
# One run per method (the same pool and clusters, redrawn from the seed): a whole replicate
# is 2-4 h of a 2-core machine, more than a session holds, and unfinished work does not
# outlive the session's machine; a seed's four runs come one after another, so each
# finished seed is a whole replicate (docs/protocol.md).
split_methods: true
