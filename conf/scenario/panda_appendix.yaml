# @package _global_
# The paper's first additional Panda setting (Appendix C.4): the target has joints 1 and 3
# disabled; the demonstrators are an arm like it, one with joint 1 disabled and the full arm,
# 1e5 interaction steps each. (The second additional setting, target joints 1, 3 and 4, is not
# offered: with its elbow disabled no arm of that kind can push the box in this model.)
# Everything else as in panda.yaml.
scenario: panda
source_names: ${oc.dict.keys:panda.sources}

panda:
  target: {disabled: [1, 3]}
  sources:
    joints_1_3: {disabled: [1, 3], rule: straight, steps: 100000}
    joint_1: {disabled: [1], rule: left, steps: 100000}
    no_joints: {disabled: [], rule: right, steps: 100000}
  max_episode_steps: 200

demos: {fraction: 1.0}
cluster: {n_clusters: 10, sub_length: 20}
gail: {n_envs: 16, n_steps: 256}
transfer: {steps: 300000}
imitate: {steps: 1000000, seeds: [0, 1], eval_every: 100000, eval_episodes: 10}
evaluate: {episodes: 50}
