# @package _global_
# Driving's default budget: one whole `dvc repro` in under 180 s on an idle 2-core CPU
# (benchmarks/pipeline.py). About half of `full`'s: chosen on the mixed pool's validation seeds
# 101-103 and replicated on fresh seeds (docs/protocol.md, docs/results.md).
cluster: {joint_iters: 300}
transfer: {steps: 300000}     # per cluster
imitate: {steps: 393216, eval_every: 131072}
