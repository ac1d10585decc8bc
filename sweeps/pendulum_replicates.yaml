# oodil sweep sweeps/pendulum_replicates.yaml -o results/sweeps/pendulum_replicates
# Scenario pendulum (Pendulum-v1, g 10; sources g 2, 5, 9.5, 10.5, 15): 5 whole-pipeline
# replicates on fresh seeds (0 made the conf, 1 is the validation pool), every method with the
# same final budget (imitate.steps). The experts are trained once, under seed 0, and reused by
# every replicate: a replicate redraws the pool, the clusters and every GAIL.
scenario: pendulum
compositions: {"40:40:10:10:40": []}
methods: [ours, naive_gail, oracle]
seeds: [2, 3, 4, 5, 6]
experts: data/models/experts
