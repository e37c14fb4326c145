"""
Launch the four vs_ros nodes with one scenario file (ROS 2 installs with ros2launch).

    ros2 launch vs_ros servo.launch.py config:=/path/to/scenario.yaml

``config`` defaults to the package's ``config/four_points_45deg.yaml``; every
node reads its own section (and the ``/**`` one) of that parameter file.
``single_process:=true`` runs them in one process (the ``compose`` executable).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition, UnlessCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

NODES = ('sim_robot', 'feature_extractor', 'spherical_features', 'controller')


def generate_launch_description():
    """Return the four nodes (or the composed process) with the chosen parameter file."""
    default = os.path.join(get_package_share_directory('vs_ros'), 'config',
                           'four_points_45deg.yaml')
    config = LaunchConfiguration('config')
    single = LaunchConfiguration('single_process')
    actions = [
        DeclareLaunchArgument('config', default_value=default,
                              description='scenario parameter file'),
        DeclareLaunchArgument('single_process', default_value='false',
                              description='run the four nodes in one process'),
        # no name=: it would rename all four nodes, so none would read its own section
        Node(package='vs_ros', executable='compose', output='screen',
             parameters=[config], condition=IfCondition(single)),
    ]
    for n in NODES:
        actions.append(Node(package='vs_ros', executable=n, name=n, output='screen',
                            parameters=[config], condition=UnlessCondition(single)))
    return LaunchDescription(actions)
