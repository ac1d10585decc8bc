# @package _global_
# Driving's quick budget (`-S driving_budget=quick`): about half of `full`'s, a whole
# `dvc repro` in ~160 s on a 2-core CPU. A smoke run, not a comparison: at it the final GAIL is
# too short for any weighting to show, even the labels' (`oracle` 0.485 against `naive_gail`
# 0.485 success, IQM of 10 replicates on the mixed pool; docs/results.md, docs/protocol.md).
cluster: {joint_iters: 300}
transfer: {steps: 300000}     # per cluster
imitate: {steps: 393216, eval_every: 131072}
