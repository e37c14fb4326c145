"""Start-up and shutdown shared by every vs_ros node (``ros2 run`` entry points)."""

from __future__ import annotations

import os
import re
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


class WarnOnce:
    """
    Log a warning once per *cause*, not once per message.

    The cause is the key with numbers and quoted values removed (a stream of
    malformed inputs that differ only in their values logs one line).
    """

    def __init__(self, logger):
        self._logger = logger
        self._seen: set[str] = set()

    def __call__(self, key: str, text: str) -> None:
        """Log ``text`` unless a warning with the same cause was already logged."""
        cause = re.sub(r"'[^']*'?|\d+", '#', key)[:32]
        if cause not in self._seen:
            self._seen.add(cause)
            self._logger.warning(text)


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


def main_for(*factories: Callable[[], Node], args=None) -> int:
    """
    Init rclpy, build the node(s), spin them in one executor, shut down cleanly.

    One factory for a node's own process; several for ``compose`` (all nodes
    in one process).  Returns 2 on a parameter error, 0 otherwise.
    """
    rclpy.init(args=args if args is not None else sys.argv)
    nodes: list[Node] = []
    try:
        executor = make_executor()
        for factory in factories:
            nodes.append(factory())
            executor.add_node(nodes[-1])
        executor.spin()
    except ParameterError as exc:
        print(f'[vs_ros] parameter error: {exc}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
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
