<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>usv_bringup</name>
  <version>0.1.0</version>
  <description>Graph files, launch files, the usv-cas CLI, the task node, bag record and replay.</description>
  <maintainer email="maintainers@usv-cas.org">usv-cas maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>usv_msgs</exec_depend>
  <exec_depend>usv_core</exec_depend>
  <exec_depend>usv_ros</exec_depend>
  <exec_depend>usv_model</exec_depend>
  <exec_depend>usv_perception</exec_depend>
  <exec_depend>usv_colregs</exec_depend>
  <exec_depend>usv_fcsmpc</exec_depend>
  <exec_depend>usv_cas</exec_depend>
  <exec_depend>usv_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>usv_perception</exec_depend>
  <exec_depend>usv_bridge</exec_depend>
  <!-- foxglove_node: the Foxglove SDK (PyPI foxglove-sdk; no rosdep key yet) -->
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <exec_depend>python3-pydantic</exec_depend>
  <exec_depend>python3-dask-pip</exec_depend>
  <exec_depend>python3-distributed-pip</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <exec_depend>usv_bridge</exec_depend>
  <exec_depend>python3-pymavlink-pip</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
