schema: usv-scenario/1
name: coop-overtaking
description: >-
  Sun et al. 2018, Sect. VI-A-2-c, Fig. 18: the own ship (OV) overtakes a target vessel (TV) that runs
  the same CAS but whose maximum thruster speed is limited to 2000 r/min (about 2.75 m/s), among static
  obstacles; OV keeps clear (Rule 13) and, with obstacles to starboard, passes on TV's port side. The
  paper does not publish the geometry: start points, goals and obstacles are ours.
duration_s: 300.0
own_ship:
  id: OV
  position: {east: 0.0, north: 0.0}
  course_deg: 90.0
  speed_mps: 0.0
  goal: {east: 1000.0, north: 100.0, radius_m: 20.0}
vessels:
  - id: TV
    behavior: cas
    position: {east: 160.2, north: 0.0}
    course_deg: 90.0
    speed_mps: 2.7
    goal: {east: 1400.0, north: 0.0, radius_m: 20.0}
    cas: {n_max_rpm: 2000.0}
static_obstacles:
  # shoals on the starboard side of the lane (and two islets to port): the overtaker goes to port
  - {type: circle, id: S1, east: 405.5, north: -71.5, radius_m: 56.4}
  - {type: circle, id: S2, east: 572.4, north: -54.4, radius_m: 31.9}
  - {type: circle, id: S3, east: 388.7, north: -106.8, radius_m: 32.2}
  - {type: circle, id: S4, east: 775.1, north: 279.0, radius_m: 46.0}
  - {type: circle, id: S5, east: 436.2, north: 204.1, radius_m: 47.8}
disturbance: none
target_reports: exact
seed: 0
