# Command to the pod: propulsion angle and thruster speed, issued once per control interval.

std_msgs/Header header                  # stamp: instant the command was issued
builtin_interfaces/Time state_stamp     # stamp of the OwnShipState this command answers
float64 delta_cmd_rad                   # commanded propulsion angle delta_r, + = bow to starboard [rad]
float64 n_cmd_rps                       # commanded thruster speed n [r/s]
bool safe_stop                          # true when this is the safe command (stale input, emergency)
