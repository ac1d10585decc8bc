# oodil sweep sweeps/halfcheetah_feasible.yaml -o results/sweeps/halfcheetah_feasible --executor local --workers 2
# The physical variant (conf/scenario/halfcheetah_feasible.yaml): the non-transferable sources
# have one leg 3x stronger than the target's, so the target cannot replay them. Same methods,
# budgets and seeds as halfcheetah_table4.yaml; its own experts (four TRPO, seed 0) reused,
# committed in experts/halfcheetah_feasible (experts/README.md).
scenario: halfcheetah_feasible
compositions: {"2:2:5:5": []}
methods: [ours, naive_gail, fmdp, oracle]
seeds: [2, 3, 4]
experts: experts/halfcheetah_feasible
# One run per method (the same pool and clusters, redrawn from the seed): a whole replicate
# is 2-4 h of a 2-core machine, more than a session holds, and unfinished work does not
# outlive the session's machine; a seed's four runs come one after another, so each
# finished seed is a whole replicate (docs/protocol.md).
split_methods: true
