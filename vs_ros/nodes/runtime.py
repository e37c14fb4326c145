"""Start-up and shutdown shared by every vs_ros node (``ros2 run`` entry points)."""

from __future__ import annotations

import os
import sys
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from ..core.params import ParameterError

#: topic names (relative, so a namespace or a remap moves them)
TOPIC_IMAGE = 'camera/image_raw'
TOPIC_CAMERA_INFO = 'camera/camera_info'
TOPIC_POSE = 'camera/pose'
TOPIC_MEASUREMENTS = 'measurements'
TOPIC_FEATURES = 'features'
TOPIC_DESIRED = 'features/desired'
TOPIC_CMD = 'cmd_twist'
TOPIC_STATUS = 'status'

#: environment variable that picks the executor: ``single`` (default) or ``events``
EXECUTOR_ENV = 'VS_ROS_EXECUTOR'


def make_executor():
    """
    Return the executor the nodes spin in.

    ``SingleThreadedExecutor`` by default.  ``VS_ROS_EXECUTOR=events`` selects
    rclpy's experimental ``EventsExecutor`` (Jazzy), which dispatches
    callbacks from middleware events instead of rebuilding a wait set.  It is
    opt-in and experimental: with it the four-node closed loop sent no
    command within 120 s on this machine (docs/PERFORMANCE.md).  Where it
    does not exist, the single-threaded one is used.
    """
    if os.environ.get(EXECUTOR_ENV, 'single').strip().lower() == 'events':
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            pass
        else:
            return EventsExecutor()
    return SingleThreadedExecutor()


def main_for(factory: Callable[[], Node], args=None) -> int:
    """Init rclpy, build the node, spin until Ctrl-C / SIGTERM, shut down cleanly."""
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    try:
        node = factory()
        executor = make_executor()
        executor.add_node(node)
        executor.spin()
    except ParameterError as exc:
        print(f'[vs_ros] parameter error: {exc}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            stop = getattr(node, 'on_shutdown', None)
            if stop is not None:
                try:
                    stop()
                except Exception:  # noqa: BLE001 - shutting down anyway
                    pass
            node.destroy_node()
        if rclpy.ok():
            rclpy.try_shutdown()
    return 0
