rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 106000000000
  files:
  - duration:
      nanoseconds: 106000000000
    message_count: 987
    path: coop-crossing.mcap
    starting_time:
      nanoseconds_since_epoch: 0
  message_count: 987
  relative_file_paths:
  - coop-crossing.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 0
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 107
    topic_metadata:
      name: /clock
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: rosgraph_msgs/msg/Clock
      type_description_hash: 
        RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564
  - message_count: 106
    topic_metadata:
      name: /usv/state
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/OwnShipState
      type_description_hash: 
        RIHS01_5d6d1cd6488670140f39943369b84665e7aafde7e492d77843639b17780a5060
  - message_count: 106
    topic_metadata:
      name: /usv/targets
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 10
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/TargetTrackArray
      type_description_hash: 
        RIHS01_3ff28995be27b20a776f6f17af295adf1b97ea32fc1fc3434381b8d269163ca3
  - message_count: 1
    topic_metadata:
      name: /usv/obstacles
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/ObstacleArray
      type_description_hash: 
        RIHS01_0db1f1340b73755c8c5eacb652dafae49caaad79564541e64147ccc7c73319ed
  - message_count: 15
    topic_metadata:
      name: /usv/goal
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: geometry_msgs/msg/PointStamped
      type_description_hash: 
        RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897
  - message_count: 106
    topic_metadata:
      name: /usv/encounters
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 10
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/EncounterArray
      type_description_hash: 
        RIHS01_307e5b75ca15eee7cabb6e4be9c0bf314d718830a36519654dd5629714eda143
  - message_count: 106
    topic_metadata:
      name: /usv/pod_cmd
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/PodCommand
      type_description_hash: 
        RIHS01_a469cb4cf564be81fb265e2e91cce0b6c743f9999e1b0d4a2409d17c1ca4a02d
  - message_count: 106
    topic_metadata:
      name: /tv/state
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/OwnShipState
      type_description_hash: 
        RIHS01_5d6d1cd6488670140f39943369b84665e7aafde7e492d77843639b17780a5060
  - message_count: 106
    topic_metadata:
      name: /tv/targets
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 10
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/TargetTrackArray
      type_description_hash: 
        RIHS01_3ff28995be27b20a776f6f17af295adf1b97ea32fc1fc3434381b8d269163ca3
  - message_count: 1
    topic_metadata:
      name: /tv/obstacles
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/ObstacleArray
      type_description_hash: 
        RIHS01_0db1f1340b73755c8c5eacb652dafae49caaad79564541e64147ccc7c73319ed
  - message_count: 15
    topic_metadata:
      name: /tv/goal
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: geometry_msgs/msg/PointStamped
      type_description_hash: 
        RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897
  - message_count: 106
    topic_metadata:
      name: /tv/encounters
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 10
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/EncounterArray
      type_description_hash: 
        RIHS01_307e5b75ca15eee7cabb6e4be9c0bf314d718830a36519654dd5629714eda143
  - message_count: 106
    topic_metadata:
      name: /tv/pod_cmd
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 0
          sec: 0
        depth: 1
        durability: volatile
        history: keep_last
        lifespan:
          nsec: 0
          sec: 0
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 0
          sec: 0
        reliability: reliable
      serialization_format: cdr
      type: usv_msgs/msg/PodCommand
      type_description_hash: 
        RIHS01_a469cb4cf564be81fb265e2e91cce0b6c743f9999e1b0d4a2409d17c1ca4a02d
  version: 9
