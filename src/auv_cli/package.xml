<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_cli</name>
  <version>0.1.0</version>
  <description>The workspace's one command on PATH, auv: auv bag info|play|record, auv analyze, auv run-scenario, auv make-params, auv bench.</description>
  <maintainer email="auv-formation@example.com">AUV formation team</maintainer>
  <license>Apache-2.0</license>

  <!-- the top of the package graph: it dispatches to the packages' main functions -->
  <exec_depend>auv_bag</exec_depend>
  <exec_depend>auv_analysis</exec_depend>
  <exec_depend>auv_bringup</exec_depend>
  <exec_depend>auv_sweep</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
