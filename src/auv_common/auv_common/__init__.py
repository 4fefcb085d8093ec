"""The graph runtime shared by every node: ``core`` (pure) and ``ros`` (rclpy)."""
