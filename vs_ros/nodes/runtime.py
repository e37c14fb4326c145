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

#: environment variable that picks the executor: ``events`` (default) or ``single``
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
    Return the executor the nodes spin in (run it with :func:`spin`).

    rclpy's ``EventsExecutor`` (Jazzy, ``rclpy.experimental``) by default: it
    dispatches callbacks from middleware events in C++ instead of rebuilding a
    wait set in Python for every callback, which cuts the cost of one hop
    between two nodes about threefold (docs/PERFORMANCE.md §5).
    ``VS_ROS_EXECUTOR=single`` selects the ``SingleThreadedExecutor``, which is
    also used where the events executor does not exist.
    """
    if os.environ.get(EXECUTOR_ENV, 'events').strip().lower() != 'single':
        try:
            from rclpy.experimental import EventsExecutor
        except ImportError:
            pass
        else:
            return EventsExecutor()
    return SingleThreadedExecutor()


def spin(executor, context=None) -> None:
    """
    Execute callbacks until the context shuts down.

    The events executor is driven by ``spin_once`` in a loop: its own
    ``spin()`` in the rclpy 7.1.6 wheels blocks without dispatching anything
    (not even timers; ``spin_once`` dispatches them), a defect of that build.
    """
    if isinstance(executor, SingleThreadedExecutor):
        executor.spin()
        return
    context = context or rclpy.get_default_context()
    while context.ok():
        executor.spin_once(timeout_sec=0.5)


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
        kind = 'single' if isinstance(executor, SingleThreadedExecutor) else 'events'
        for factory in factories:
            nodes.append(factory())
            executor.add_node(nodes[-1])
            nodes[-1].get_logger().info(f'executor: {kind}')
        spin(executor)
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
