# Defaults of usv_sim sim_node (every parameter is declared with a description in the node).
/**:
  ros__parameters:
    real_time_factor: 0.0        # 0.0 = lockstep: wait for the pod_cmd answering each state
    substeps: 2                  # RK4 steps per 0.1 s
    lockstep_timeout_s: 2.0      # wall time to wait for a pod_cmd before a missed deadline
    command_timeout_s: 3.0       # sim time without pod_cmd before the safe command (n = 0, delta = 0)
    startup_timeout_s: 120.0
    settle_s: 2.0
    min_state_subscribers: 3     # tracker, colregs, fcsmpc of each vessel
    progress_period_s: 20.0
