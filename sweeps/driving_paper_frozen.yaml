# oodil sweep sweeps/driving_paper_frozen.yaml -o results/sweeps/driving_paper_frozen --executor local --workers 2
# Driving on the paper pool under issue 1/4's frozen imitator (docs/protocol.md, "The
# imitator"): the recipe of conf/scenario/driving.yaml, 600k steps per cluster, 1.57M final
# steps for every method (driving_budget=frozen), the last policy kept. 10 whole-pipeline
# replicates of ours, naive_gail, fmdp and oracle on fresh seeds (0, 1-10, 101-103, 201-210
# and 301-320 ran or chose earlier settings). One run per seed holds every method, so a
# replicate's methods share its pool and clusters. Frozen 2026-12-24 before its first run.
scenario: driving
compositions:
  paper: [driving_pool=paper, driving_budget=frozen]
methods: [ours, naive_gail, fmdp, oracle]
seeds: [401, 402, 403, 404, 405, 406, 407, 408, 409, 410]
overrides: []
