<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_common</name>
  <version>0.1.0</version>
  <description>Code shared by the AUV formation packages: pure CDR codecs of the project's messages.</description>
  <maintainer email="auv-formation@example.com">AUV formation team</maintainer>
  <license>Apache-2.0</license>

  <!-- auv_common.core imports the standard library only (no ROS, no numpy) -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>rclpy</test_depend>
  <test_depend>auv_interfaces</test_depend>
  <test_depend>tf2_msgs</test_depend>
  <!-- the tests also read the bag schema text with auv_bringup.bag; not declared, so that
       auv_bringup can depend on auv_common without a cycle -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
