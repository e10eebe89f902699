cmake_minimum_required(VERSION 3.8)
project(usv_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/OwnShipState.msg"
  "msg/TargetTrack.msg"
  "msg/TargetTrackArray.msg"
  "msg/Obstacle.msg"
  "msg/ObstacleArray.msg"
  "msg/Encounter.msg"
  "msg/EncounterArray.msg"
  "msg/PodCommand.msg"
  "msg/CasStatus.msg"
  DEPENDENCIES std_msgs geometry_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
