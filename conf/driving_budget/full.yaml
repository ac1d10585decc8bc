# @package _global_
# Driving's replicated budget (`-S driving_budget=full`): what docs/results.md's Driving rows
# ran at (sweeps/driving_weights_*.yaml), chosen by time to quality (docs/protocol.md).
cluster: {joint_iters: 600}   # was the paper's 2000: the same purity on validation pools
transfer: {steps: 600000}     # per cluster (at 196k the final GAIL on Eq. 6's weights failed)
imitate: {steps: 786432, eval_every: 131072}  # was 1.5M and 150k
