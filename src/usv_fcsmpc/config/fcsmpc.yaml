# Defaults of usv_fcsmpc fcsmpc_node (the FCS-MPC settings come from the scenario vessel's cas: block).
/**:
  ros__parameters:
    sync_wait_s: 0.2             # wait for targets + encounters of a state's instant
    stale_intervals: 2.0         # state older than 2 control intervals: safe command
