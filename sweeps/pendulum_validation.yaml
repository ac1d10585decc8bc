# oodil sweep sweeps/pendulum_validation.yaml -o results/sweeps/pendulum_validation
# The validation pool of scenario pendulum (docs/protocol.md): seed 1, on which the GAIL recipe
# was chosen; it checks the frozen settings end to end and is never reported as a result.
# The experts are trained once (oodil params scenario=pendulum; dvc repro -s experts...).
scenario: pendulum
compositions: {"40:40:10:10:40": []}
methods: [ours, naive_gail, oracle]
seeds: [1]
experts: data/models/experts
