# oodil sweep sweeps/halfcheetah_table4_frozen.yaml -o results/sweeps/halfcheetah_table4_frozen --executor local --workers 2
# The paper's Table 4 at 2:2:5:5 (leg force (1, 0.9), (0.9, 1), (1, 0.05), (0.05, 1); target
# (1, 1)) under issue 1/4's frozen imitator (docs/protocol.md, "The imitator"):
# conf/scenario/halfcheetah.yaml as it stands, 1M steps per cluster, 3M final, the last policy
# kept (the same settings as halfcheetah_table4.yaml, whose seeds 2-4 ran under older code and
# stay that grid's record). 5 whole-pipeline replicates of ours, naive_gail, fmdp and oracle;
# fresh seeds (0 and 1 chose settings). Frozen 2026-12-24 before its first run.
scenario: halfcheetah
compositions: {"2:2:5:5": []}
methods: [ours, naive_gail, fmdp, oracle]
seeds: [5, 6, 7, 8, 9]
experts: experts/halfcheetah
# One run per method (the same pool and clusters, redrawn from the seed): a whole replicate
# is 2-4 h of a 2-core machine, more than a session holds; a seed's four runs come one after
# another, so each finished seed is a whole replicate (docs/protocol.md).
split_methods: true
