# oodil sweep sweeps/panda_replicates.yaml -o results/sweeps/panda_replicates --cpus-per-job 2
# Panda's main setting (conf/scenario/panda.yaml: 10 % of the paper's steps, 300k per cluster,
# 1M final) with the label-free final-policy rule (imitate.select: least_distinguishable),
# 3 whole-pipeline replicates of ours, naive_gail, fmdp and oracle. Pool seeds 0 (first choices) and
# 101 (validation) are not used. About 1.6 h of both cores per replicate (docs/results.md#panda).
scenario: panda
compositions: {"main": []}
methods: [ours, naive_gail, fmdp, oracle]
seeds: [1, 2, 3]
