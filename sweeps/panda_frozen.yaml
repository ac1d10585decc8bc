# oodil sweep sweeps/panda_frozen.yaml -o results/sweeps/panda_frozen --executor local --workers 1 --cpus-per-job 2
# Panda's main setting under issue 1/4's frozen imitator (docs/protocol.md, "The imitator"):
# conf/scenario/panda.yaml as it stands (10 % of the paper's steps, 300k per cluster, 1M
# final for every method, `imitate.select: least_distinguishable` with a checkpoint every
# 100k steps and the untrained policy no longer a candidate, `gail.disc_lr` back at 1e-3).
# 5 whole-pipeline replicates of ours, naive_gail, fmdp and oracle on fresh seeds (0 made the
# first choices, 101 is the validation pool, 1-3 ran panda_replicates.yaml at disc_lr 1e-4,
# kept as that grid's record). One run per seed holds every method (about 1.6 h of both
# cores: the demos stage's PyBullet pushes are a third of an hour and are drawn once).
# Frozen 2026-12-25 before its first run.
scenario: panda
compositions: {"main": []}
methods: [ours, naive_gail, fmdp, oracle]
seeds: [4, 5, 6, 7, 8]
