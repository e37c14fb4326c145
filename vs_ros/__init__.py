"""vs_ros: visual servoing for ROS 2 Jazzy — spherical-projection features and learned J⊕."""

__version__ = '0.1.0'
