schema: usv-suite/1
name: traffic-random
description: >-
  200 random scenes of 2-6 constant-velocity targets, each on a track whose unaltered CPA with the own
  ship falls between 90 s and 240 s with a miss distance of at most 120 m, from any direction at 2-14 m/s;
  starts at least 300 m apart. Own ship 10 m/s on course 000, goal 500 m beyond the last CPA window, 600 s to get there.
kind: traffic
cases: 200
seed: 2026
targets: [2, 6]
own_ship: {id: OV, position: {east: 0.0, north: 0.0}, course_deg: 0.0, speed_mps: 10.0,
           cas: {cruise_speed_mps: 10.0}}  # the speed the mission asks for: the start speed
cpa_time_s: [90.0, 240.0]
target_speed_mps: [2.0, 14.0]
cpa_offset_m: [-120.0, 120.0]
min_start_separation_m: 300.0
goal_beyond_cpa_m: 500.0
duration_s: 600.0         # several targets: room for several manoeuvres before the goal
