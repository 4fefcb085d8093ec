cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(geometry_msgs REQUIRED)

# The file list and dependencies of ROS 2 Jazzy's tf2_msgs.  Upstream also passes
# ADD_LINTER_TESTS (ament_lint tests; those wheels and tools are not installed here)
# and installs a ros1_bridge mapping rule (no ros1_bridge here); both left out.  Neither
# enters the type hashes, which depend on the definitions only.
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TF2Error.msg"
  "msg/TFMessage.msg"
  "srv/FrameGraph.srv"
  "action/LookupTransform.action"
  DEPENDENCIES builtin_interfaces geometry_msgs
)

ament_package()
