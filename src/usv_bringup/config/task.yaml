# Defaults of usv_bringup task_node.
/**:
  ros__parameters:
    waypoints: [0.0]             # flat [east1, north1, ...] [m]; [0.0] = the scenario vessel's goal
    arrival_radius_m: 20.0
    check_period_s: 0.1
    republish_period_s: 1.0      # heartbeat of the latched goal
