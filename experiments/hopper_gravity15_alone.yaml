# oodil sweep experiments/hopper_gravity15_alone.yaml -o results/sweeps/hopper_gravity15_alone --workers 1
# Probe (validation seeds 0 and 1, never the reported 5-7; docs/experiments/hopper_gravity15_alone.md):
# is the ~800-1100 ceiling of Hopper's `oracle` at 3M final steps set by its demonstrations?
# Plain GAIL (`naive_gail`, an unweighted pool) on 10 trajectories of gravity 15 and 10 of
# gravity 9.8 (whose expert falls in part of its episodes), against 20 of gravity 15 alone (its
# expert runs the full 1000 steps); both pools hold 1 trajectory of gravity 2 and 1 of gravity 1
# (the runs asked for 0, which the code before commit 23169a7 rounded up to 1; 0 is refused
# now, so the pools are written out as they were). The grid's frozen settings
# (sweeps/hopper_table2_full.yaml) and the committed experts.
scenario: hopper
compositions:
  "10:10:1:1": [hopper.trajectories.gravity_15=10, hopper.trajectories.gravity_9p8=10,
                hopper.trajectories.gravity_2=1, hopper.trajectories.gravity_1=1]
  "20:1:1:1": [hopper.trajectories.gravity_15=20, hopper.trajectories.gravity_9p8=1,
               hopper.trajectories.gravity_2=1, hopper.trajectories.gravity_1=1]
methods: [naive_gail]
seeds: [0, 1]
experts: experts/hopper
