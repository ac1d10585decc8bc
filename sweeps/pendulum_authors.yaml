# oodil sweep sweeps/pendulum_authors.yaml -o results/sweeps/pendulum_authors --executor local
# Issue 1/5 on Pendulum: Driving's frozen choice (the authors' transferability: sigma of the
# mean logit per trajectory, each cluster's GAIL from its own start states, one input scaling;
# docs/protocol.md, 2026-12-17) applied unchanged to scenario pendulum, beside naive_gail and
# oracle, on fresh seeds 201-205 (0 made the conf, 1 was validation, 2-6 the Eq. 6 replicates).
# Experts trained once under seed 0 and reused, as in pendulum_replicates.yaml.
scenario: pendulum
compositions: {"40:40:10:10:40": []}
methods: [ours, naive_gail, oracle]
seeds: [201, 202, 203, 204, 205]
overrides: [transfer.score=trajectory_logit, transfer.starts=own, transfer.scaling=pool]
experts: data/models/experts
