# @package _global_
# Driving's budget under issue 1/4's frozen imitator (`-S driving_budget=frozen`): `full`'s
# weights budget with the final GAIL at 1.57M steps, which solved the left and middle start
# bands of both validation pools where 786k did not (docs/protocol.md, "The imitator").
cluster: {joint_iters: 600}
transfer: {steps: 600000}     # per cluster
imitate: {steps: 1572864, eval_every: 262144}
