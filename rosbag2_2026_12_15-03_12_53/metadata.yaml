rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 505203438
  starting_time:
    nanoseconds_since_epoch: 1797304373730472065
  message_count: 340
  topics_with_message_count:
  - topic_metadata:
      name: /rt198_28413/odom
      type: nav_msgs/msg/Odometry
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0
    message_count: 340
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - rosbag2_2026_12_15-03_12_53_0.mcap
  files:
  - path: rosbag2_2026_12_15-03_12_53_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1797304373730472065
    duration:
      nanoseconds: 505203438
    message_count: 340
  custom_data:
    auv_bringup.project_version: 7503d50-dirty
    auv_bringup.seed: '-1'
  ros_distro: jazzy
