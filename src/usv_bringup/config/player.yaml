# Defaults of usv_bringup player_node.
/**:
  ros__parameters:
    rate: 1.0                    # 1.0 = the recorded timing; 0.0 = as fast as possible
    start_paused_s: 0.5          # wall time to let subscribers match before the first message
    linger_s: 1.0                # stay up after the last message until deliveries complete
