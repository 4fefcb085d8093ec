<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_bringup</name>
  <version>0.1.0</version>
  <description>Scenarios, the monolithic reference runner, node parameters of a run, benchmark.</description>
  <maintainer email="auv-formation@example.com">AUV formation team</maintainer>
  <license>Apache-2.0</license>

  <!-- metrics of the runner -->
  <exec_depend>auv_analysis</exec_depend>
  <!-- the recorder of a run's node list (nodes.txt: auv_bag record) -->
  <exec_depend>auv_bag</exec_depend>
  <exec_depend>auv_dynamics_sim</exec_depend>
  <exec_depend>auv_lq_controller</exec_depend>
  <exec_depend>formation_planner</exec_depend>
  <exec_depend>auv_acomms</exec_depend>
  <exec_depend>target_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>auv_common</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <!-- the benchmark's no-math floor (bench_floor.py) publishes the graph's message types -->
  <exec_depend>auv_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
