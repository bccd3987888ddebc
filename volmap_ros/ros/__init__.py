"""The rclpy nodes: the only modules of the package that import rclpy."""
