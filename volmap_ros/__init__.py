"""volmap_ros: VolMap LiDAR segmentation for a five-LiDAR cocoon, as a ROS 2 Jazzy package."""

__version__ = '0.1.0'
