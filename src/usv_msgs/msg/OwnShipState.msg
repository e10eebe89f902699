# State of one pod-driven vessel in frame `map` (REP-103: ENU, x east, y north), body FLU.
# The propulsion angles keep the paper's sign (positive turns the bow to starboard), because they are
# actuator angles that the pod reports that way; conversions.py in each package maps to the NED core.

std_msgs/Header header      # stamp: the instant of this state; frame_id: map
string id                   # vessel id, e.g. OV
float64 x_m                 # east position [m]
float64 y_m                 # north position [m]
float64 yaw_rad             # heading, counter-clockwise from east [rad]
float64 u_mps               # surge velocity, body forward [m/s]
float64 v_mps               # sway velocity, body left (FLU) [m/s]
float64 r_radps             # yaw rate, counter-clockwise positive [rad/s]
float64 delta_rad           # actual propulsion angle delta, positive = bow to starboard [rad]
float64 delta_rate_radps    # its rate d(delta)/dt, the steering gear's second state (eq. 8) [rad/s]
float64 delta_cmd_rad       # commanded propulsion angle delta_r in force [rad]
float64 n_rps               # thruster speed n [r/s]
float64 radius_m            # own-ship safety radius (half the length, paper eq. 25) [m]
