# usv-cas model parameters: the paper's identified Lanxin USV (Sun et al. 2018, Table 2, Sect. III).
# SI units, radians. Load with usv_model.params.ModelParams.load(); every key is optional (defaults
# are these values) and an unknown key is an error.
model:
  m11: 2652.25          # surge inertia incl. added mass [kg], eq. (6)
  d11: 848.05           # surge linear damping [kg/s]
  m22: 2825.29          # sway inertia incl. added mass [kg]
  d22: 10161.62         # sway linear damping [kg/s]
  m33: 4201.26          # yaw inertia incl. added mass [kg m^2]
  d33: 22719.39         # yaw linear damping [kg m^2/s]
  length_m: 7.02        # hull length L [m]; pod lever arm L/2, eq. (7); own-ship radius L/2
  # T = k_T n^2 (eq. 7), calibrated from the top speed 11.0 m/s at 4000 r/min: d11 * 11 / (4000/60)^2
  k_thrust: 2.0989237499999995   # [N s^2]
  omega_n: 2.84         # steering gear natural frequency [rad/s], eq. (8)
  zeta: 1.53            # steering gear damping ratio [-]
  gain_k: 1.02          # steering gear gain K [-]
  delta_max_rad: 0.5235987755982988        # |delta| <= 30 deg
  delta_cmd_rate_radps: 0.08726646259971647  # pod slew limit 5 deg/s on the command delta_r
  n_max_rps: 66.66666666666667             # 4000 r/min
  n_rate_rps2: 6.7                         # |dn/dt| <= 6.7 r/s^2
