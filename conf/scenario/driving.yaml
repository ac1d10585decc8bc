# @package _global_
# The paper's Driving setting (§5.2): rule-based demonstrators, a few minutes on 2 cores.
scenario: driving
source_names: ${oc.dict.keys:driving.sources}  # one experts@<name> stage per source

driving:
  target: {obstacles: [0.4, 0.25], speed: 1.0}
  sources:               # by name ('p' for the decimal point: DVC reads '.' in a key as a
                         # level); steps = the paper's interaction steps (before `fraction`)
    obstacles_0p1_0p5_speed_1: {obstacles: [0.1, 0.5], speed: 1.0, steps: 500000}
    obstacles_0p5_0p25_speed_1: {obstacles: [0.5, 0.25], speed: 1.0, steps: 2500000}
    obstacles_0p25_0p25_speed_5: {obstacles: [0.25, 0.25], speed: 5.0, steps: 2500000}
  max_episode_steps: 700 # time limit of the target env while training and evaluating
