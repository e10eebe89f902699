# Defaults of usv_colregs colregs_node (the COLREGs settings come from the scenario vessel's cas: block).
/**:
  ros__parameters:
    sync_wait_s: 0.1
    control_interval_s: 1.0      # one assessment per interval (the scenario CAS setting wins)
    max_state_age_s: 2.0
