"""
The vs_ros topics a bag records: relative name, message type and QoS role.

The names repeat :mod:`vs_ros.nodes.runtime` (a test keeps them equal) so
that reading and plotting a bag does not need rclpy.  ``msgtype`` ``None``
means "whatever the graph advertises" (``cmd_twist`` is TwistStamped or
Twist depending on the controller's ``stamped`` parameter).

QoS roles: ``sensor`` (best effort, volatile — images, camera_info),
``reliable`` and ``latched`` (reliable + transient local — desired features).
"""

from __future__ import annotations

import importlib
from typing import NamedTuple


class TopicSpec(NamedTuple):
    """One recorded topic."""

    name: str               # relative to the recording node's namespace
    msgtype: str | None     # ROS 2 type name, None = take it from the graph
    qos: str                # 'sensor' | 'reliable' | 'latched'


IMAGE = 'camera/image_raw'
CAMERA_INFO = 'camera/camera_info'
POSE = 'camera/pose'
MEASUREMENTS = 'measurements'
FEATURES = 'features'
DESIRED = 'features/desired'
CMD = 'cmd_twist'
STATUS = 'status'
JOINT_STATES = 'joint_states'

TOPICS: dict[str, TopicSpec] = {t.name: t for t in (
    TopicSpec(IMAGE, 'sensor_msgs/msg/Image', 'sensor'),
    TopicSpec(CAMERA_INFO, 'sensor_msgs/msg/CameraInfo', 'sensor'),
    TopicSpec(POSE, 'geometry_msgs/msg/PoseStamped', 'reliable'),
    TopicSpec(MEASUREMENTS, 'sensor_msgs/msg/JointState', 'reliable'),
    TopicSpec(FEATURES, 'sensor_msgs/msg/JointState', 'reliable'),
    TopicSpec(DESIRED, 'sensor_msgs/msg/JointState', 'latched'),
    TopicSpec(CMD, None, 'reliable'),
    TopicSpec(STATUS, 'diagnostic_msgs/msg/DiagnosticArray', 'reliable'),
    TopicSpec(JOINT_STATES, 'sensor_msgs/msg/JointState', 'reliable'),
)}

#: accepted types for ``cmd_twist``
CMD_TYPES = ('geometry_msgs/msg/TwistStamped', 'geometry_msgs/msg/Twist')

#: ``custom_data`` key of the bag metadata holding the target points (JSON ``[[x, y, z], ...]``)
TARGET_POINTS_KEY = 'vs_ros.target_points'


def resolve(name: str, namespace: str = '/') -> str:
    """Absolute topic name of a relative ``name`` in ``namespace`` (absolute names pass)."""
    if not name or name.endswith('/') or '//' in name:
        raise ValueError(f'invalid topic name {name!r}')
    if name.startswith('/'):
        return name
    ns = namespace if namespace.startswith('/') else '/' + namespace
    return ns.rstrip('/') + '/' + name


def message_class(msgtype: str):
    """Import the rclpy message class of ``pkg/msg/Name`` (ValueError if impossible)."""
    parts = msgtype.split('/')
    if len(parts) != 3 or parts[1] != 'msg' or not all(parts):
        raise ValueError(f'not a ROS 2 message type name: {msgtype!r}')
    try:
        return getattr(importlib.import_module(f'{parts[0]}.msg'), parts[2])
    except (ImportError, AttributeError) as exc:
        raise ValueError(f'message type {msgtype} is not importable: {exc}') from None


#: ``custom_data`` keys written by ``vs-ros run --record``: the scenario file's name and YAML
#: text, the run's one-line result, and the machine it ran on (``vs-ros plot`` shows them)
SCENARIO_NAME_KEY = 'vs_ros.scenario_name'
SCENARIO_KEY = 'vs_ros.scenario_yaml'
RESULT_KEY = 'vs_ros.result'
MACHINE_KEY = 'vs_ros.machine'
