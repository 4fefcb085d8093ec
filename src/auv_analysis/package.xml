<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_analysis</name>
  <version>0.1.0</version>
  <description>Run metrics, the chapter-6 figures, and the analysis of recorded bags and runner output.</description>
  <maintainer email="auv-formation@example.com">AUV formation team</maintainer>
  <license>Apache-2.0</license>

  <!-- bags: BagReader, and the std_msgs/String reader -->
  <exec_depend>auv_bag</exec_depend>
  <!-- the graph's codecs and find_config (auv_analysis/_codecs.py; moving to auv_common) -->
  <!-- the acoustic packet codec and the formation slots -->
  <exec_depend>formation_planner</exec_depend>
  <!-- the link counters' totals (metrics.link_metrics: channel.total_counters) -->
  <exec_depend>auv_acomms</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>auv_common</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- The tests take their reference histories from the monolithic runner (auv_bringup) and
       write bags from real messages (nav_msgs, sensor_msgs, std_msgs, rosgraph_msgs).
       auv_bringup is not declared: it depends on this package, and the workspace test
       suite (make test) runs with everything built. -->
  <test_depend>geometry_msgs</test_depend>
  <test_depend>python3-mcap</test_depend>
  <test_depend>nav_msgs</test_depend>
  <test_depend>sensor_msgs</test_depend>
  <test_depend>std_msgs</test_depend>
  <test_depend>rosgraph_msgs</test_depend>

  <test_depend>builtin_interfaces</test_depend>
  <test_depend>target_sim</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
