"""The pure core of the graph runtime (numpy and the standard library only; no ROS)."""
