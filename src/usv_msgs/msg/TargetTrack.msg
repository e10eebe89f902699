# One other vessel as reported (AIS, radar, simulator) or as tracked, in frame `map` (ENU).

uint8 SOURCE_SIM=0
uint8 SOURCE_AIS=1
uint8 SOURCE_RADAR=2
uint8 SOURCE_MAVLINK=3

std_msgs/Header header      # stamp: instant the position refers to; frame_id: map
string id                   # target id (MMSI for AIS, name in a scenario)
uint8 source                # one of SOURCE_*
float64 x_m                 # east position [m]
float64 y_m                 # north position [m]
float64 course_rad          # course over ground, counter-clockwise from east [rad]
float64 speed_mps           # speed over ground, >= 0 [m/s]
float64 radius_m            # safety radius of the target [m]
