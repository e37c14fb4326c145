"""Start-up and shutdown shared by every vs_ros node (``ros2 run`` entry points)."""

from __future__ import annotations

import os
import re
import signal
import sys
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from ..core.params import ParameterError
from ..core.scenarios.schema import read_yaml
from ..ros.overrides import check_overrides, set_process_arguments

#: topic names (relative, so a namespace or a remap moves them)
TOPIC_IMAGE = 'camera/image_raw'
TOPIC_CAMERA_INFO = 'camera/camera_info'
TOPIC_POSE = 'camera/pose'
TOPIC_MEASUREMENTS = 'measurements'
TOPIC_FEATURES = 'features'
TOPIC_DESIRED = 'features/desired'
TOPIC_CMD = 'cmd_twist'
TOPIC_STATUS = 'status'
#: an arm's joint positions (sim_robot, or ros2_control) and the controller's joint velocities
TOPIC_JOINT_STATES = 'joint_states'
TOPIC_JOINT_COMMANDS = 'joint_commands'

#: environment variable that picks the executor: ``events`` (default) or ``single``
EXECUTOR_ENV = 'VS_ROS_EXECUTOR'


class OptionalSubscription:
    """
    A subscription that exists only while wanted (a live parameter), made and dropped in place.

    Each message a node takes costs 0.5-0.8 ms of CPU here (issue 18), so a node does
    not subscribe to what its configuration does not read.  ``callback`` is not called
    for a message the executor delivers after the subscription was destroyed (the
    events executor does so for a message or two); ``on_drop`` runs when it is
    dropped, to forget what it fed (stale once it is back).
    """

    def __init__(self, node: Node, msg_type, topic: str, callback, qos,
                 on_drop: Callable[[], None] | None = None):
        self._node, self._args = node, (msg_type, topic, self._deliver, qos)
        self._callback, self._on_drop = callback, on_drop
        self._sub = None

    @property
    def active(self) -> bool:
        """Return True while subscribed."""
        return self._sub is not None

    def want(self, wanted: bool) -> None:
        """Subscribe when ``wanted`` and not subscribed; unsubscribe (and ``on_drop``) when not."""
        if wanted and self._sub is None:
            self._sub = self._node.create_subscription(*self._args)
        elif not wanted and self._sub is not None:
            self._node.destroy_subscription(self._sub)
            self._sub = None
            if self._on_drop is not None:
                self._on_drop()

    def _deliver(self, msg) -> None:
        if self._sub is not None:
            self._callback(msg)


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


def make_executor(context=None):
    """
    Return the executor the nodes spin in (run it with :func:`spin`), in ``context``.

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
            return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


class StopSignals:
    """
    SIGINT / SIGTERM ask the spin loop to stop; nothing is raised inside a callback.

    rclpy's own handler shuts the context down from the signal, so a callback
    running at that moment fails (``[FATAL] Exception in 'subscriptions'
    callback`` under the events executor) and Python's default SIGINT raises
    ``KeyboardInterrupt`` wherever the interpreter happens to be.  Here the
    handler only sets a flag; the loop in :func:`spin` sees it between two
    ``spin_once`` calls and the nodes are destroyed before rclpy shuts down.
    """

    def __init__(self):
        self.requested = False
        self._old = {}

    def __enter__(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._on_signal)
            except ValueError:      # not the main thread: leave the handlers alone
                pass
        return self

    def _on_signal(self, signum, frame) -> None:
        self.requested = True

    def __exit__(self, *exc):
        for sig, old in self._old.items():
            signal.signal(sig, old)
        return False


def spin(executor, context=None, stop: StopSignals | None = None) -> None:
    """
    Execute callbacks until the context shuts down or ``stop`` is requested.

    Both executors are driven by ``spin_once`` in a loop: the events
    executor's own ``spin()`` in the rclpy 7.1.6 wheels blocks without
    dispatching anything (not even timers; ``spin_once`` dispatches them), a
    defect of that build, and the loop is where a stop request is seen.
    """
    context = context or rclpy.get_default_context()
    while context.ok() and not (stop is not None and stop.requested):
        executor.spin_once(timeout_sec=0.25)


def check_params_files(args) -> None:
    """
    Read every ``--params-file`` of ``args`` first: a clear error instead of an rcl traceback.

    A missing file, malformed YAML (file and line), a duplicate key or an
    empty file raise :class:`ParameterError`.
    """
    args = list(args or [])
    for i, a in enumerate(args):
        if a == '--params-file':
            if i + 1 >= len(args):
                raise ParameterError('--params-file needs a file name')
            path = args[i + 1]
            if not os.path.isfile(path):
                raise ParameterError(f'parameter file not found: {path}')
            if not isinstance(read_yaml(path), dict):
                raise ParameterError(f'{path}: top level must be a mapping of node names')


def wants_help(args) -> bool:
    """Return True when ``-h`` / ``--help`` is among the node's own arguments (not rcl's)."""
    args = list(args or [])[1:]
    own = args[:args.index('--ros-args')] if '--ros-args' in args else args
    return any(a in ('-h', '--help') for a in own)


def usage(factories, args) -> str:
    """Return a node's ``--help``: how to run it, then its module docstring."""
    prog = os.path.basename(str(list(args or ['node'])[0])).removesuffix('.py')
    if prog in ('', '__main__', '-m', '-c'):
        prog = factories[0].__module__.rsplit('.', 1)[-1]
    docs = []
    for f in factories:
        doc = (sys.modules[f.__module__].__doc__ or f.__doc__ or '').strip()
        if doc and doc not in docs:
            docs.append(doc)
    return (f'usage: ros2 run vs_ros {prog} [--ros-args [--params-file FILE] '
            '[-p name:=value] [-r __ns:=/namespace]]\n\n'
            'A parameter the node does not declare (a typo) stops it with exit code 2; '
            '`ros2 param describe` (or the README) lists the parameters.\n\n'
            + '\n\n'.join(docs))


def main_for(*factories: Callable[[], Node], args=None) -> int:
    """
    Init rclpy, build the node(s), spin them in one executor, shut down cleanly.

    One factory for a node's own process; several for ``compose`` (all nodes
    in one process).  Returns 2 on a parameter error (printed on one line: a bad
    value, a bad file, an override the node does not declare), 0 on ``--help``, 0
    otherwise, also after SIGINT / SIGTERM (a clean stop).
    """
    args = args if args is not None else sys.argv
    if wants_help(args):
        print(usage(factories, args))
        return 0
    try:
        check_params_files(args)
    except ParameterError as exc:
        print(f'[vs_ros] parameter error: {exc}', file=sys.stderr)
        return 2
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # noqa: BLE001 - rcl argument errors: one line, not a traceback
        print(f'[vs_ros] cannot start: {str(exc).strip().splitlines()[0]}', file=sys.stderr)
        return 2
    nodes: list[Node] = []
    set_process_arguments(args, shared_cli=len(factories) > 1)
    with StopSignals() as stop:
        try:
            executor = make_executor()
            kind = 'single' if isinstance(executor, SingleThreadedExecutor) else 'events'
            for factory in factories:
                if stop.requested:
                    break
                nodes.append(factory())
                # a typo in a parameter file or a -p: refused, as vs-ros refuses it (nodes
                # with DeclaredParameters were checked before they logged anything)
                check_overrides(nodes[-1], args, shared_cli=len(factories) > 1)
                executor.add_node(nodes[-1])
                nodes[-1].get_logger().info(f'executor: {kind}')
            spin(executor, stop=stop)
        except ParameterError as exc:
            print(f'[vs_ros] parameter error: {exc}', file=sys.stderr)
            return 2
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            for node in nodes:
                stop_node = getattr(node, 'on_shutdown', None)
                if stop_node is not None:
                    try:
                        stop_node()
                    except Exception:  # noqa: BLE001 - shutting down anyway
                        pass
                node.destroy_node()
            if rclpy.ok():
                rclpy.try_shutdown()
            set_process_arguments(None)     # (main_for run in a test process: forget them)
    return 0
