<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_common</name>
  <version>0.2.0</version>
  <description>The graph runtime shared by every node of the AUV formation: a pure core (parameter specs, wire codecs, the lockstep step inbox, live set and barrier policy, input screening, the topic table) and its ROS part (graph node base, QoS, parameter declaration, main, container).</description>
  <maintainer email="auv-formation@example.com">AUV formation team</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>ament_index_python</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- make test's two lanes (auv_common.testing.lanes, loaded only under pytest-xdist) -->
  <test_depend>python3-pytest-xdist</test_depend>
  <test_depend>auv_interfaces</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <!-- the acoustic codec tests also read the bag schema text of the bag package; not
       declared, so that the bag package can depend on auv_common without a cycle -->

  <test_depend>python3-rosbags-pip</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
