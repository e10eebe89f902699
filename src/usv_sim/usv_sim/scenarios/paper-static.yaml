schema: usv-scenario/1
name: paper-static
description: >-
  Sun et al. 2018, Sect. VI-A-1, Fig. 14(a) and Table 3 "static": 30 random circular obstacles of radius
  10-60 m in an 1100 m x 1100 m area; start and goal at opposite corners. The paper does not publish its
  map or random seed: this field is our own seeded draw of the same kind, so the figures are comparable in
  kind, not number for number.
duration_s: 400.0
own_ship:
  id: OV
  position: {east: 50.0, north: 50.0}
  course_deg: 90.0            # Table 2: initial course 90 deg
  speed_mps: 0.0              # Table 2: initial speed 0, initial thruster speed 0
  goal: {east: 1050.0, north: 1050.0, radius_m: 20.0}
vessels: []
static_obstacles:
  - {type: random_circles, count: 30, radius_m: [10.0, 60.0], east: [0.0, 1100.0], north: [0.0, 1100.0],
     seed: 20, clear_of: [[50.0, 50.0], [1050.0, 1050.0]], clear_radius_m: 80.0}
disturbance: none
target_reports: exact
seed: 0
