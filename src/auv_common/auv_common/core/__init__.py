"""Pure modules (standard library only: no rclpy, no message packages)."""
