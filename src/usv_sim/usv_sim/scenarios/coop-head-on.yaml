schema: usv-scenario/1
name: coop-head-on
description: >-
  Sun et al. 2018, Sect. VI-A-2-a, Fig. 16: head-on between the own ship (OV) and a target vessel (TV)
  running the same CAS, model and parameters; both must alter to starboard and pass port to port (Rule
  14), in a sparse field of static obstacles. The paper does not publish the geometry: start points,
  goals and obstacles are ours, placed so that the head-on forms at full speed with obstacles near the
  passing lane.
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
    position: {east: 1000.0, north: 30.0}
    course_deg: 270.0
    speed_mps: 0.0
    goal: {east: 0.0, north: 30.0, radius_m: 20.0}
static_obstacles:
  - {type: circle, id: S1, east: 300.0, north: 220.0, radius_m: 40.0}
  - {type: circle, id: S2, east: 650.0, north: -230.0, radius_m: 50.0}
  - {type: circle, id: S3, east: 800.0, north: 260.0, radius_m: 30.0}
disturbance: none
target_reports: exact
seed: 0
