# @package driving
# A second Driving pool (issue 2/6, item 7): `-S driving_pool=mixed`. Most demonstrations come
# from a pure-pursuit driver with twice the paper's steering noise whose own road has one wide
# gap on the left: it drives every start to it, and only the paths that cross it right of the
# target's left obstacle (about 18 %) are drivable by the target. So one source splits its own
# paths between drivable and not, and uniform weights imitate mostly the paths that crash.
sources:
  obstacles_0p1_0p5_speed_1: {obstacles: [0.1, 0.5], speed: 1.0, steps: 2500000,
                              controller: pursuit, noise: 0.2}
  obstacles_0p5_0p25_speed_1: {obstacles: [0.5, 0.25], speed: 1.0, steps: 500000}
  obstacles_0p25_0p25_speed_5: {obstacles: [0.25, 0.25], speed: 5.0, steps: 1000000,
                                noise: 0.05}
