# Defaults of usv_fcsmpc.fcsmpc_node (written by scripts/write_node_configs.py from the config
# dataclasses the node declares its parameters from; `ros2 param describe` shows ranges).
/**:
  ros__parameters:
    # FcsMpcConfig
    delta_rate_radps: 0.08726646259971647  # Change rate of the propulsion angle command, delta-dot of eq. (14) [rad/s]
    delta_step_rad: 0.017453292519943295  # Discrete propulsion angle delta_d of eq. (16) [rad]
    delta_max_rad: 0.5235987755982988  # Maximum propulsion angle delta_m of eq. (15), (21) [rad]
    n_rate_rps2: 6.7  # Change rate of the thruster speed, n-dot of eq. (14) [r/s^2]
    n_step_rps: 1.7  # Discrete thruster speed n_d of eq. (16) (1.7 r/s = 100 r/min) [r/s]
    n_max_rps: 66.66666666666667  # Maximum thruster speed n_max of eq. (15) [r/s]
    prediction_time_s: 15.0  # Prediction time t_p [s]
    control_interval_s: 1.0  # Control update interval Delta t of eq. (14) [s]
    integration_step_s: 0.25  # RK4 step of the prediction; divides the prediction time [s]
    safety_sample_s: 0.5  # Interval of the clearance samples over the prediction (a multiple of integration_step_s) [s]
    distance_range_m: 200.0  # Distance range d_r of eq. (18) [m]
    d_max_m: 200.0  # d_max of eq. (18): the safety value with nothing within d_r [m]
    safety_lookahead_m: 200.0  # Look-ahead ray along the predicted end course that also bounds do_i (0 = the literal eq. 18) [m]
    stand_on_extremis_tcpa_s: 15.0  # A stand-on target enters f2 only once 0 < TCPA <= this (Rule 17(a)(ii), (b)) [s]
    weights: [1.0, 2.0, 1.0, 0.5, 0.25]  # Weights (alpha, beta, gamma, lambda, zeta) of eq. (24)
    own_radius_m: 3.51  # Own-ship radius R_USV of eq. (25) (L/2) [m]
    dcpa_max_m: 300.0  # DCPA_max of eq. (13), when the controller assesses risk itself [m]
    tcpa_min_s: 30.0  # TCPA_min of eq. (13), when the controller assesses risk itself [s]
    mode: seamanlike  # Decision mode: seamanlike (the cost of usv_fcsmpc.seamanlike) or paper (eq. 17-24 as the paper writes them)
    paper_detection_range_m: 500.0  # Paper mode: the detection area of Table 2; farther targets are dropped before the decision [m]
    hold_s: 4.0  # Seamanlike: stage 1 holds each candidate's command this long, then releases delta to 0 [s]
    steady_after_s: 14.0  # Seamanlike: stage 1 ends this long after the decision, when the released hull has steadied (a multiple of safety_sample_s) [s]
    cpa_horizon_s: 120.0  # Seamanlike: stage 2 continues the steady course to this time; each candidate's CPA with every target is taken over both stages [s]
    passing_distance_m: 100.0  # Seamanlike: the clearance kept from every vessel at the CPA (14 hull lengths) [m]
    passing_buffer_m: 10.0  # Seamanlike: the steep part of the CPA cost starts this far beyond passing_distance_m (for the sailed track's departure from the predicted one) [m]
    cpa_margin_m: 50.0  # Seamanlike: the CPA cost falls to 0 at passing_distance_m + this (saturating) [m]
    static_clearance_m: 40.0  # Seamanlike: clearance from static obstacles beyond which the static track costs nothing [m]
    static_lookahead_s: 20.0  # Seamanlike: the static track is max(safety_lookahead_m, speed x this) long [s]
    cruise_speed_mps: 0.0  # Seamanlike: the speed the mission asks for; 0 = the hull's top speed at n_max [m/s]
    route_weight: 3.0  # Seamanlike: weight of the course offset from the guidance course (SB-MPC)
    port_offset_factor: 1.5  # Seamanlike: course offsets to port cost this many times more than to starboard (Hagen et al. 2018)
    speed_weight: 4.0  # Seamanlike: weight of the speed loss of the ordered thruster speed (SB-MPC)
    cpa_weight: 4.0  # Seamanlike: weight of the saturating CPA cost per target
    close_weight: 20.0  # Seamanlike: weight of the extra cost of a CPA inside the passing distance
    static_weight: 30.0  # Seamanlike: weight of the static-obstacle cost
    colregs_weight: 6.0  # Seamanlike: weight of each COLREGs penalty (Rules 14, 15, 17(c))
    apparent_weight: 3.0  # Seamanlike: weight of the penalty on an alteration that is not readily apparent (Rule 8(b), PSB-MPC)
    readily_apparent_course_rad: 0.5235987755982988  # Seamanlike: a course alteration is readily apparent from this on [rad]
    readily_apparent_speed_frac: 0.5  # Seamanlike: a speed reduction is readily apparent from this fraction of the onset speed on
    stand_on_weight: 5.0  # Seamanlike: weight of the stand-on penalty, peaked at the onset course and speed (MOOS-IvP, PSB-MPC)
    stand_on_course_rad: 0.08726646259971647  # Seamanlike: course deviation scale of the stand-on penalty [rad]
    stand_on_speed_frac: 0.1  # Seamanlike: speed deviation scale of the stand-on penalty (a fraction of the onset speed)
    stand_on_act_tcpa_s: 45.0  # Seamanlike, Rule 17(a)(ii): the stand-on vessel acts alone once 0 < TCPA <= this while the CPA is below passing_distance_m [s]
    transition_weight: 2.0  # Seamanlike: cost of passing a target on the other side than the last decision chose (Hagen et al. 2018)
    change_weight: 0.05  # Seamanlike: cost of moving the propulsion angle command
    n_change_weight: 0.005  # Seamanlike: cost of moving the thruster speed command
    reversal_hold_s: 10.0  # Seamanlike: a candidate reversing the delta (or n) command within this of the last reversal is eliminated (no chattering) [s]
    goal_radius_m: 20.0  # Seamanlike: a candidate passing this close to the goal is on its route [m]
    # ModelParams
    model.m11: 2652.25  # Surge inertia incl. added mass, eq. (6) (Table 2) [kg]
    model.d11: 848.05  # Linear surge damping, eq. (6) (Table 2) [kg/s]
    model.m22: 2825.29  # Sway inertia incl. added mass, eq. (6) (Table 2) [kg]
    model.d22: 10161.62  # Linear sway damping, eq. (6) (Table 2) [kg/s]
    model.m33: 4201.26  # Yaw inertia incl. added mass, eq. (6) (Table 2) [kg m^2]
    model.d33: 22719.39  # Linear yaw damping, eq. (6) (Table 2) [kg m^2/s]
    model.length_m: 7.02  # Hull length L; the pod's lever arm in eq. (7) is L/2 [m]
    model.k_thrust: 2.0989237499999995  # Lumped thrust coefficient k_T of T = k_T n^2, eq. (7) (calibrated: 11.0 m/s at 4000 r/min) [N s^2]
    model.omega_n: 2.84  # Steering gear natural frequency, eq. (8) (Table 2) [rad/s]
    model.zeta: 1.53  # Steering gear damping ratio, eq. (8) (Table 2)
    model.gain_k: 1.02  # Steering gear gain K, eq. (8) (Table 2)
    model.delta_max_rad: 0.5235987755982988  # Mechanical limit of the propulsion angle [rad]
    model.delta_cmd_rate_radps: 0.08726646259971647  # Slew limit of the commanded angle delta_r (hardware) [rad/s]
    model.n_max_rps: 66.66666666666667  # Maximum thruster speed [r/s]
    model.n_rate_rps2: 6.7  # Slew limit of the thruster speed [r/s^2]
    # FcsMpcNodeSettings
    sync_wait_s: 0.2  # Wall time to wait for the targets and encounters of a state's instant before deciding without them [s]
    stale_intervals: 2.0  # A state older than this many control intervals (ROS time) is stale: safe command
