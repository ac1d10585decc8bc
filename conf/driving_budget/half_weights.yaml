# @package _global_
# Driving's default budget: `full`'s final GAIL (786k steps per method) with half its weights'
# budget (clustering and the per-cluster GAILs), so a whole `dvc repro` of `ours`, `naive_gail`
# and `oracle` fits in 180 s on an idle 2-core CPU (benchmarks/pipeline.py). `naive_gail` and
# `oracle` use neither cluster nor transfer: they are `full`'s (docs/protocol.md).
cluster: {joint_iters: 300}
transfer: {steps: 300000}     # per cluster
imitate: {steps: 786432, eval_every: 131072}
