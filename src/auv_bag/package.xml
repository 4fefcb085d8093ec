<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_bag</name>
  <version>0.1.0</version>
  <description>Rosbag2-layout MCAP bags: writer, reader (with recovery), info summary, recorder and player nodes.</description>
  <maintainer email="auv-formation@example.com">AUV formation team</maintainer>
  <license>Apache-2.0</license>

  <!-- ParamSpec / validate_flat / declare_specs / raw_stamp_ns, through auv_bag/_compat.py
       (moving to auv_common) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rosidl_parser</exec_depend>
  <!-- optional: get_message_class uses rosidl_runtime_py when it is installed -->
  <exec_depend>rosidl_runtime_py</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- mcap: pip only (requirements.txt: mcap, with zstandard and lz4 for chunk compression);
       no rosdep key, so it is not declared as an exec_depend -->
  <exec_depend>auv_common</exec_depend>
  <exec_depend>mcap-ros2-support</exec_depend>
  <exec_depend>python3-mcap</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- pip: rosbags and mcap-ros2-support, the independent readers of the tests -->
  <test_depend>nav_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>geometry_msgs</test_depend>
  <test_depend>diagnostic_msgs</test_depend>

  <test_depend>builtin_interfaces</test_depend>
  <test_depend>python3-rosbags-pip</test_depend>
  <test_depend>python3-zstandard</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
