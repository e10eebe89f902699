schema: usv-suite/1
name: encounters-standard
description: >-
  The standard single-target encounter matrix (after Woerner et al., Autonomous Robots 2019): head-on,
  crossing give-way (target from starboard), crossing stand-on (target from port), overtaking and being
  overtaken, each over 5 relative target courses x 3 speed ratios x 3 CPA offsets (225 cases). Own ship
  10 m/s on course 000, the unaltered tracks meet at t = 150 s, the goal 500 m beyond the CPA, no
  obstacles, no disturbance.
kind: encounters
own_ship: {id: OV, position: {east: 0.0, north: 0.0}, course_deg: 0.0, speed_mps: 10.0,
           cas: {cruise_speed_mps: 10.0}}  # the speed the mission asks for: the start speed
cpa_time_s: 150.0
goal_beyond_cpa_m: 500.0
target_radius_m: 3.51
situations:
  head_on:            # reciprocal courses within the Rule 14 tolerance (22.5 deg)
    relative_course_deg: [160.0, 170.0, 180.0, 190.0, 200.0]
    speed_ratio: [0.5, 1.0, 1.5]
    cpa_offset_m: [-60.0, 0.0, 60.0]
  crossing_give_way:  # target from starboard, crossing right to left (Rules 15, 16)
    relative_course_deg: [225.0, 247.5, 270.0, 292.5, 315.0]
    speed_ratio: [0.7, 1.0, 1.5]
    cpa_offset_m: [-60.0, 0.0, 60.0]
  crossing_stand_on:  # target from port, crossing left to right (Rule 17)
    relative_course_deg: [45.0, 67.5, 90.0, 112.5, 135.0]
    speed_ratio: [0.7, 1.0, 1.5]
    cpa_offset_m: [-60.0, 0.0, 60.0]
  overtaking:         # a slower target ahead (Rule 13, own ship keeps clear)
    relative_course_deg: [340.0, 350.0, 0.0, 10.0, 20.0]
    speed_ratio: [0.2, 0.35, 0.5]
    cpa_offset_m: [-60.0, 0.0, 60.0]
  overtaken:          # a faster target from astern (Rule 13 for the target, Rule 17 for the own ship)
    relative_course_deg: [345.0, 352.5, 0.0, 7.5, 15.0]
    speed_ratio: [1.5, 2.0, 2.5]
    cpa_offset_m: [-60.0, 0.0, 60.0]
