<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_sweep</name>
  <version>0.1.0</version>
  <description>Batch sweeps of seeded runs on Dask (runner or node graph), pass/fail mission evaluation, result tables and heatmaps.</description>
  <maintainer email="auv-formation@example.com">AUV formation team</maintainer>
  <license>Apache-2.0</license>

  <!-- scenarios, the monolithic runner, metrics, bag analysis, the launcher's make_params -->
  <exec_depend>auv_bringup</exec_depend>
  <!-- the runner's core (imported through auv_bringup.runner) -->
  <exec_depend>auv_dynamics_sim</exec_depend>
  <exec_depend>auv_lq_controller</exec_depend>
  <exec_depend>formation_planner</exec_depend>
  <exec_depend>target_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>auv_analysis</exec_depend>
  <exec_depend>auv_common</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
