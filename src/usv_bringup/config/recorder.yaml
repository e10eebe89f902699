# Defaults of usv_bringup recorder_node (every parameter is declared with a description in the node).
/**:
  ros__parameters:
    flush_period_s: 0.5          # wall time between flushes: a SIGKILL loses at most this much (< 1 s)
