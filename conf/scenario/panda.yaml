# @package _global_
# The paper's Franka Panda setting (§5.3): push a box from x = 0.5 to x = 0.81 with an arm whose
# joints 1 and 3 are disabled, from the scripted pushes of arms with other joints disabled.
# Rules and the replay that decides `transferable`: oodil/scenarios/panda.py.
scenario: panda
source_names: ${oc.dict.keys:panda.sources}

panda:
  target: {disabled: [1, 3]}
  sources:               # by name; disabled = the paper's joint numbers (1..7), rule = the
                         # scripted push: straight | left | right (a swing out to y = ±0.15 m
                         # first); steps = the paper's interaction steps (before `fraction`)
    joint_1: {disabled: [1], rule: straight, steps: 1000000}
    joint_4: {disabled: [4], rule: straight, steps: 100000, held: {"4": -1.6}}
                         # the elbow held at -1.6 rad, not at home (-2.69): held at home this
                         # arm's hand cannot follow the push line (it stops 0.52 m short;
                         # `python experiments/panda_reach.py`); at -1.6 it pushes with the hand
                         # turned back, the box ~10 cm ahead of the fingertips
    joint_6: {disabled: [6], rule: right, steps: 1000000}
  max_episode_steps: 200 # 30 Hz control: 6.7 s

demos: {fraction: 0.1}   # 2e5 of the paper's 2e6 steps: ~1/3 h of PyBullet on 2 cores
cluster: {n_clusters: 10, sub_length: 20}  # the paper's K and sub-trajectory length for Panda
gail: {n_envs: 16, n_steps: 256, terminal: bootstrap, disc_updates: 2}
                         # bootstrap: the push ends at the goal, and GAIL's positive reward then
                         # teaches the policy to stop the box short of it. Measured on one
                         # cluster of straight pushes (666 trajectories, 300k steps, 20
                         # episodes): success 0.0 with `end` (box left at x ~ 0.71), 0.8 with
                         # `bootstrap`. disc_updates 2 (not 16): with 16 the discriminator wins
                         # and the same cluster's policy collapses by 1M steps (success 0.0,
                         # mean D on its own demos 0.033); with 2 it ends at 0.6 (D 0.127).
                         # disc_lr stays at the default 1e-3: 1e-4, first chosen on the reported
                         # pool, did no better on the validation pool (seed 101; 0.0 and 0.1
                         # success against 0.8 and 0.0, 600k steps; docs/protocol.md)
transfer: {steps: 300000}
imitate: {steps: 1000000, seeds: [0, 1], eval_every: 100000, eval_episodes: 10,
          select: least_distinguishable, checkpoint_every: 100000}
                         # Panda's GAIL swings between success 0 and 1 from one 200k-step
                         # check to the next, so the last policy is a coin toss; the checkpoint
                         # kept is chosen without reward or labels (docs/protocol.md)
evaluate: {episodes: 50}
