# oodil sweep sweeps/halfcheetah_table4.yaml -o results/sweeps/halfcheetah_table4 --executor local --workers 2
# The paper's Table 4 at 2:2:5:5 (leg force (1, 0.9), (0.9, 1), (1, 0.05), (0.05, 1); target
# (1, 1)), at the scenario's defaults, 3 whole-pipeline replicates of ours, naive_gail, fmdp
# and oracle. The paper's labels are a convention here: the target can replay every source
# (benchmarks/halfcheetah_replay.py). Experts trained once under seed 0, committed in
# experts/halfcheetah (experts/README.md) and reused.
scenario: halfcheetah
compositions: {"2:2:5:5": []}
methods: [ours, naive_gail, fmdp, oracle]
seeds: [2, 3, 4]
experts: experts/halfcheetah
# One run per method (the same pool and clusters, redrawn from the seed): a whole replicate
# is 2-4 h of a 2-core machine, more than a session holds, and unfinished work does not
# outlive the session's machine; a seed's four runs come one after another, so each
# finished seed is a whole replicate (docs/protocol.md).
split_methods: true
