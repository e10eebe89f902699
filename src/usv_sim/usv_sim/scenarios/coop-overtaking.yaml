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
  goal: {east: 1000.0, north: 0.0, radius_m: 20.0}
vessels:
  - id: TV
    behavior: cas
    position: {east: 200.0, north: 0.0}
    course_deg: 90.0
    speed_mps: 2.7
    goal: {east: 1300.0, north: 0.0, radius_m: 20.0}
    cas: {n_max_rpm: 2000.0}
static_obstacles:
  - {type: circle, id: S1, east: 450.0, north: -130.0, radius_m: 60.0}
  - {type: circle, id: S2, east: 620.0, north: -110.0, radius_m: 45.0}
  - {type: circle, id: S3, east: 300.0, north: 230.0, radius_m: 40.0}
  - {type: circle, id: S4, east: 800.0, north: 220.0, radius_m: 50.0}
disturbance: none
target_reports: exact
seed: 0
