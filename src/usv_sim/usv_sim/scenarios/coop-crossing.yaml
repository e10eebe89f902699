schema: usv-scenario/1
name: coop-crossing
description: >-
  Sun et al. 2018, Sect. VI-A-2-b, Fig. 17: crossing between the own ship (OV, heading east) and a
  target vessel (TV, heading south from OV's port side) running the same CAS with the same initial
  speed. OV is in LCS and stands on; TV is in RCS, gives way and passes astern of OV (Rule 15). The
  paper does not publish the geometry: start points and goals are ours, on a collision course.
duration_s: 300.0
own_ship:
  id: OV
  position: {east: 0.0, north: 0.0}
  course_deg: 90.0
  speed_mps: 8.0
  goal: {east: 1000.0, north: 0.0, radius_m: 20.0}
vessels:
  - id: TV
    behavior: cas
    position: {east: 500.0, north: 500.0}
    course_deg: 180.0
    speed_mps: 8.0
    goal: {east: 500.0, north: -500.0, radius_m: 20.0}
static_obstacles: []
disturbance: none
target_reports: exact
seed: 0
