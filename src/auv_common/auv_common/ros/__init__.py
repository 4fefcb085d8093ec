"""The ROS part of the graph runtime: QoS, parameter declaration, the graph node, main."""
