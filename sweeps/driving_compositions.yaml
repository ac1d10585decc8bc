# oodil sweep sweeps/driving_compositions.yaml -o data/sweep/driving   (README: Scaling out)
# Driving with the default budgets: the paper's pool, and one with five times the demonstrations
# of the (transferable) left-band source. 2 compositions x 2 methods x 2 seeds = 8 runs.
scenario: driving
compositions:
  paper: [driving_pool=paper, driving_budget=full]
  more_left: [driving_pool=paper, driving_budget=full, driving.sources.obstacles_0p1_0p5_speed_1.steps=2500000]
methods: [ours, naive_gail]
seeds: [0, 1]
overrides: []
