schema: usv-scenario/1
name: harbor-dynamic-disturbed
description: >-
  Sun et al. 2018, Sect. VI-B, Fig. 23(b-h) and Table 4 case C: the harbour with the eq. (27) disturbance on every pod-driven vessel, a cooperative target vessel (TV, same CAS) met head-on first, then DO1 and DO2 (10 m/s) crossing from the right (RCS), the second in the narrow water, and DO3 (7 m/s) head-on. Encounter geometry is ours (the paper gives speeds and order only). The paper's chart (outer sea area of the Dalian Maritime University harbour basin, Figs. 20-22, reduced 5 times) is not published as data: the islands and coastline here are our own circles in the same spirit (each coastline stretch and island as a circumcircle, eq. 26), about 1.5 km x 0.9 km of navigable water with narrow passages between islands and shore.
duration_s: 400.0
own_ship:
  id: OV
  position: {east: 60.0, north: 140.0}
  course_deg: 90.0
  speed_mps: 0.0
  goal: {east: 1480.0, north: 760.0, radius_m: 20.0}
vessels:
  - id: TV
    behavior: cas
    position: {east: 612.9, north: 62.5}
    course_deg: 274.2
    speed_mps: 6.0
    goal: {east: 80.0, north: 200.0, radius_m: 20.0}
  - {id: DO1, position: {east: 1207.4, north: -582.4}, course_deg: 339.3, speed_mps: 10.0, radius_m: 3.51}
  - {id: DO2, position: {east: 946.2, north: -832.7}, course_deg: 12.8, speed_mps: 10.0, radius_m: 3.51}
  - {id: DO3, position: {east: 121.8, north: 294.2}, course_deg: 66.9, speed_mps: 7.0, radius_m: 3.51}
static_obstacles:
  # coastline south of the basin, approximated by circumcircles (eq. 26)
  - {type: circle, id: coast-S1, east: 250.0, north: -260.0, radius_m: 300.0}
  - {type: circle, id: coast-S2, east: 800.0, north: -330.0, radius_m: 320.0}
  - {type: circle, id: coast-S3, east: 1350.0, north: -250.0, radius_m: 300.0}
  # coastline north of the basin
  - {type: circle, id: coast-N1, east: 150.0, north: 1180.0, radius_m: 380.0}
  - {type: circle, id: coast-N2, east: 750.0, north: 1250.0, radius_m: 330.0}
  # islands (convex parts of the chart, eq. 26)
  - {type: circle, id: island-1, east: 420.0, north: 330.0, radius_m: 75.0}
  - {type: circle, id: island-2, east: 700.0, north: 560.0, radius_m: 60.0}
  - {type: circle, id: island-3, east: 960.0, north: 300.0, radius_m: 55.0}
  - {type: circle, id: island-4, east: 1150.0, north: 560.0, radius_m: 70.0}
  - {type: circle, id: island-5, east: 1300.0, north: 300.0, radius_m: 45.0}
disturbance: paper
target_reports: exact
seed: 0
