# @package driving
# The paper's Driving pool (§5.2): three rule demonstrators with the paper's heading rule.
# Sources by name ('p' for the decimal point: DVC reads '.' in a key as a level); steps = the
# paper's interaction steps (before `demos.fraction`). Per source, optional: controller
# (heading | pursuit), gain, noise (see oodil/scenarios/driving.py, Demonstrator).
sources:
  obstacles_0p1_0p5_speed_1: {obstacles: [0.1, 0.5], speed: 1.0, steps: 500000}
  obstacles_0p5_0p25_speed_1: {obstacles: [0.5, 0.25], speed: 1.0, steps: 2500000}
  obstacles_0p25_0p25_speed_5: {obstacles: [0.25, 0.25], speed: 5.0, steps: 2500000}
