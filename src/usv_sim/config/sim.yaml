# Defaults of usv_sim.sim_node (written by scripts/write_node_configs.py from the config
# dataclasses the node declares its parameters from; `ros2 param describe` shows ranges).
/**:
  ros__parameters:
    # SimNodeConfig
    scenario: ''  # Scenario name (bundled) or file (usv-scenario/1)
    real_time_factor: 0.0  # 0 = lockstep with the controllers; > 0 = that multiple of wall-clock pace
    substeps: 2  # RK4 steps per 0.1 s output step
    lockstep_timeout_s: 2.0  # Lockstep: wall time to wait for the pod_cmd answering a state before keeping the last command (a missed deadline) [s]
    command_timeout_s: 3.0  # Sim time without an accepted pod_cmd after which the vessel gets the safe command n = 0, delta = 0 [s]
    startup_timeout_s: 120.0  # Wall time to wait for the graph before giving up [s]
    settle_s: 4.0  # Wall time to wait after the graph is complete (in the sim's view), for the other nodes to match each other, latched topics to reach late subscribers and every writer to match the recorder: longer than one 3 s heartbeat period of Fast DDS, which repairs a lost discovery message [s]
    # wait_for_nodes: []  (default; set a non-empty list here) Fully qualified names of nodes to wait for before t = 0
    # wait_for_subscriptions: []  (default; set a non-empty list here) Entries 'NODE_FQN TOPIC': before t = 0 each node must subscribe to its topic (the recorder to everything it records)
    lockstep_scene: false  # Lockstep: also wait for each deciding vessel's viz/scene of the instant (up to lockstep_timeout_s) before stepping on
    min_state_subscribers: 3  # Subscribers each vessel's state topic must have before t = 0 (tracker, colregs, fcsmpc)
    odom_period_s: 0.1  # Period of odom at real-time pace (sim time) [s]
    lockstep_odom_period_s: 1.0  # Period of odom in lockstep (sim time): the graph's message rate bounds the lockstep speed [s]
    log_path: ''  # Where to write the run log (.npz with a .json summary beside it); '' = none
    progress_period_s: 20.0  # Sim time between progress log lines; 0 = none [s]
