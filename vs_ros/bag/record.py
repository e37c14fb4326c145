"""
Record the vs_ros topics into a rosbag2 bag (MCAP or sqlite3), serialized, without loss.

:class:`BagRecorder` subscribes with ``raw=True`` (the callback gets the CDR
bytes, nothing is deserialised) and hands ``(topic, time, bytes)`` to a
writer thread (:class:`~vs_ros.bag.writer.DurableBagWriter`) through an
unbounded queue, so disk I/O never blocks the executor.  The bag is written
with ``rosbags.rosbag2.Writer`` (format version 9, the one Jazzy's rosbag2
writes); every connection carries the
message definition and RIHS01 type hash generated from rosbags' Jazzy
typestore, so the bag is self-describing for ``ros2 bag``, Foxglove, the
``mcap`` library and :func:`vs_ros.bag.reader.read_bag`.

Timestamps (``timestamps=``):

* ``'receive'`` (default, as ``ros2 bag record``): the recording node's
  clock when the message was taken — ROS time, so ``use_sim_time`` applies;
* ``'header'``: the message's ``header.stamp`` (read from the CDR bytes
  without deserialising); types without a header fall back to receive time.

The header stamps themselves are always inside the recorded messages.

Crash safety: every message is on disk (MCAP chunk closed, flushed and
fsynced; sqlite3 committed) at most ``flush_period`` (0.5 s) after it was
written, so a recorder killed with SIGKILL, or a power cut, loses only the
last fraction of a second; :func:`vs_ros.bag.reader.read_bag`, ``vs-ros
plot`` and ``vs-ros replay`` read such an unfinished bag and say what was
salvaged (:mod:`vs_ros.bag.salvage`).

QoS: each subscription uses the topic's reliability and durability
(sensor-data for images and camera_info, reliable otherwise, transient-local
for ``features/desired``) but a deep history (``depth``) so bursts are not
dropped at the recorder; the offered QoS written to the bag metadata is the
publisher profile of :mod:`vs_ros.ros.qos`.  Topics whose type is not fixed
(``cmd_twist``: TwistStamped or Twist) or not in the vs_ros table are
subscribed when the graph shows a publisher.

Measured (recorder and publisher in separate processes, Fast DDS, this
package's test machine): 640×480 mono8 at 90 Hz, or at 30 Hz together with
two 1 kHz JointState topics, recorded without loss; above ~2500 messages/s
in total the Python callbacks fall behind and reliable KEEP_LAST(10)
publishers overwrite samples.  Best-effort frames above ~1 MB (1280×960)
are dropped by the DDS transport itself (a plain rclpy subscriber loses
more).  Messages published in the first tens of milliseconds after the
publisher sees the recorder can be lost while discovery completes on the
recorder's side; start the recorder before the run.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import signal
import sys
import threading

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)

from .cdr import header_stamp_ns
from .topics import CMD, CMD_TYPES, message_class, TARGET_POINTS_KEY, TOPICS, TopicSpec
from .writer import (BagWriteError, Channel, DEFAULT_FLUSH_PERIOD, DurableBagWriter, STORAGES,
                     TYPESTORE as _TYPESTORE)
from ..ros.qos import LATCHED, RELIABLE, SENSOR

TIMESTAMPS = ('receive', 'header')
_PROFILES = {'sensor': SENSOR, 'reliable': RELIABLE, 'latched': LATCHED}
_DISCOVERY_PERIOD = 0.1  # s, graph polling for topics whose type comes from the graph


class RecorderError(RuntimeError):
    """The recorder cannot start or failed while writing."""


def _bag_qos(profile: QoSProfile) -> Qos:
    """Convert an rclpy profile to rosbags Qos for the ``offered_qos_profiles`` metadata."""
    zero = QosTime(0, 0)  # RMW_DURATION_UNSPECIFIED: the rmw default
    return Qos(history=QosHistory(int(profile.history)), depth=int(profile.depth),
               reliability=QosReliability(int(profile.reliability)),
               durability=QosDurability(int(profile.durability)),
               deadline=zero, lifespan=zero, liveliness=QosLiveliness.AUTOMATIC,
               liveliness_lease_duration=zero, avoid_ros_namespace_conventions=False)


def _has_header(msgtype: str) -> bool:
    fields = _TYPESTORE.fielddefs[msgtype][1]
    return bool(fields) and fields[0][0] == 'header' and fields[0][1][1] == 'std_msgs/msg/Header'


class BagRecorder:
    """
    Record vs_ros topics of ``node``'s namespace into a new bag at ``path``.

    ``topics``: relative (or absolute) names, default all of
    :data:`vs_ros.bag.topics.TOPICS`.  ``storage``: ``'mcap'`` or
    ``'sqlite3'``.  ``metadata``: extra ``custom_data`` strings for the bag
    (e.g. ``{TARGET_POINTS_KEY: json.dumps(points)}``).  The node must be
    spun by the caller's executor; :meth:`close` finalises the bag.
    """

    def __init__(self, node: Node, path, topics: list[str] | None = None, storage: str = 'mcap',
                 *, timestamps: str = 'receive', depth: int = 100,
                 metadata: dict[str, str] | None = None,
                 flush_period: float = DEFAULT_FLUSH_PERIOD, fsync: bool = True):
        """Open the bag, start the writer thread and subscribe (see the class doc)."""
        if storage not in STORAGES:
            raise ValueError(f'storage must be one of {sorted(STORAGES)}, got {storage!r}')
        if timestamps not in TIMESTAMPS:
            raise ValueError(f'timestamps must be one of {TIMESTAMPS}, got {timestamps!r}')
        if int(depth) < 1:
            raise ValueError(f'depth must be >= 1, got {depth}')
        names = list(TOPICS) if topics is None else list(topics)
        if not names:
            raise ValueError('no topics to record')
        self.node = node
        self.path = Path(path)
        self._timestamps = timestamps
        self._depth = int(depth)
        self._clock = node.get_clock()
        self._channels: dict[str, Channel] = {}
        self._subs = []
        self._pending: dict[str, TopicSpec] = {}
        self._closed = False
        self._lock = threading.Lock()
        specs = []
        for name in names:
            rel = name.lstrip('/') if name.lstrip('/') in TOPICS else name
            spec = TOPICS.get(rel, TopicSpec(name, None, 'reliable'))
            specs.append((node.resolve_topic_name(name), spec))
        self._writer = DurableBagWriter(self.path, storage, metadata=metadata,
                                        flush_period=flush_period, fsync=fsync,
                                        stamp=header_stamp_ns)
        for topic, spec in specs:
            if spec.msgtype is None:
                self._pending[topic] = spec
            else:
                self._subscribe(topic, spec.msgtype, spec)
        self._timer = (node.create_timer(_DISCOVERY_PERIOD, self._discover)
                       if self._pending else None)

    # -- subscriptions ---------------------------------------------------

    def _subscribe(self, topic: str, msgtype: str, spec: TopicSpec, offered=None) -> None:
        if msgtype not in _TYPESTORE.fielddefs:
            raise RecorderError(f'{topic}: type {msgtype} is unknown to the rosbags Jazzy '
                                'typestore, cannot write its definition')
        try:
            cls = message_class(msgtype)
        except ValueError as exc:
            raise RecorderError(f'{topic}: {exc}') from None
        profile = offered if offered is not None else _PROFILES[spec.qos]
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self._depth,
                         reliability=profile.reliability, durability=profile.durability)
        chan = Channel(topic, msgtype, [_bag_qos(profile)],
                       self._timestamps == 'header' and _has_header(msgtype))
        self._channels[topic] = chan
        clock, put = self._clock, self._writer.put

        def on_message(data: bytes) -> None:
            put(chan, clock.now().nanoseconds, data)

        sub = self.node.create_subscription(cls, topic, on_message, qos, raw=True)
        self._subs.append((sub, on_message))

    def _discover(self) -> None:
        """Subscribe pending topics once the graph shows their type."""
        if not self._pending or self._closed:
            return
        graph = dict(self.node.get_topic_names_and_types())
        for topic in [t for t in self._pending if t in graph]:
            spec = self._pending[topic]
            types = graph[topic]
            allowed = CMD_TYPES if spec.name == CMD else None
            usable = [t for t in types if (allowed is None or t in allowed)
                      and t in _TYPESTORE.fielddefs]
            if len(usable) != 1:
                self.node.get_logger().warn(
                    f'not recording {topic}: advertised types {types}', once=True)
                continue
            del self._pending[topic]
            offered = None
            if spec.name not in TOPICS:
                offered = self._offered_profile(topic)
            self._subscribe(topic, usable[0], spec, offered)
        if not self._pending and self._timer is not None:
            self._timer.cancel()

    def _offered_profile(self, topic: str) -> QoSProfile:
        """Choose QoS for a topic outside the vs_ros table from what its publishers offer."""
        infos = self.node.get_publishers_info_by_topic(topic)
        best_effort = any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
                          for i in infos)
        latched = bool(infos) and all(
            i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
        return SENSOR if best_effort else (LATCHED if latched else RELIABLE)

    # -- state -----------------------------------------------------------

    @property
    def topics(self) -> list[str]:
        """Absolute names subscribed so far (pending discovery excluded)."""
        return list(self._channels)

    @property
    def pending(self) -> list[str]:
        """Absolute names still waiting for a publisher to reveal their type."""
        return list(self._pending)

    def received(self) -> dict[str, int]:
        """Messages taken per absolute topic name."""
        return {t: c.received for t, c in self._channels.items()}

    def counts(self) -> dict[str, int]:
        """Messages written to the bag per absolute topic name."""
        return {t: c.written for t, c in self._channels.items()}

    def flushed(self) -> dict[str, int]:
        """Messages on disk (flushed or finalised) per absolute topic name."""
        return {t: c.flushed for t, c in self._channels.items()}

    def backlog(self) -> int:
        """Messages received but not yet written (queue depth)."""
        return sum(c.received - c.written for c in self._channels.values())

    def set_custom_data(self, key: str, value: str) -> None:
        """Add a ``custom_data`` entry to the bag's ``metadata.yaml`` (written at close)."""
        self._writer.set_custom_data(key, value)

    @staticmethod
    def _drain(sub, on_message) -> None:
        """Take what DDS delivered but no executor ran yet (e.g. after a SIGINT shutdown)."""
        while True:
            try:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, True)
            except Exception:  # noqa: BLE001 - handle already gone: nothing more to take
                return
            if taken is None:
                return
            on_message(taken[0])

    def close(self) -> dict[str, int]:
        """
        Stop subscribing, write what is queued, finalise the bag; return :meth:`counts`.

        Safe to call twice.  Raises :class:`RecorderError` if writing failed
        (the bag is then aborted).
        """
        with self._lock:
            if self._closed:
                return self.counts()
            self._closed = True
        if self._timer is not None:
            self._timer.cancel()
            try:
                self.node.destroy_timer(self._timer)
            except Exception:  # noqa: BLE001 - context may already be shut down
                pass
        for sub, on_message in self._subs:
            self._drain(sub, on_message)
            try:
                self.node.destroy_subscription(sub)
            except Exception:  # noqa: BLE001 - context may already be shut down
                pass
        self._subs.clear()
        try:
            self._writer.close()
        except BagWriteError as exc:
            raise RecorderError(str(exc)) from exc.__cause__
        return self.counts()

    def __enter__(self) -> 'BagRecorder':
        """Use as a context manager: the bag is closed on exit."""
        return self

    def __exit__(self, *exc) -> None:
        """Close the bag."""
        self.close()


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='vs-ros record',
                                description='Record the vs_ros topics into a rosbag2 bag '
                                            'until SIGINT/SIGTERM.')
    p.add_argument('bag', help='new bag directory (must not exist)')
    p.add_argument('--topics', nargs='+', metavar='TOPIC',
                   help=f'topics relative to the node namespace (default: {" ".join(TOPICS)})')
    p.add_argument('--storage', choices=sorted(STORAGES), default='mcap')
    p.add_argument('--timestamps', choices=TIMESTAMPS, default='receive')
    p.add_argument('--target-points', metavar='JSON',
                   help='target points [[x,y,z],...] stored in the bag metadata for plots')
    p.add_argument('--flush-period', type=float, default=DEFAULT_FLUSH_PERIOD, metavar='S',
                   help='seconds after which a received message is on disk (default '
                        f'{DEFAULT_FLUSH_PERIOD}); a crash loses at most about this much')
    p.add_argument('--node-name', default='vs_ros_recorder')
    return p


_STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def _hold_stop_signals() -> bool:
    """Block SIGINT and SIGTERM in this thread (POSIX); return whether they were blocked."""
    if not hasattr(signal, 'pthread_sigmask'):
        return False
    signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
    return True


def _release_stop_signals(held: bool) -> bool:
    """Unblock what :func:`_hold_stop_signals` blocked (pending signals arrive now)."""
    if held:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)
    return False


def record_main(argv: list[str] | None = None) -> int:
    """
    Run ``vs-ros record <bag> [options] [--ros-args ...]``; ``argv`` excludes the program.

    Spins a recorder node until SIGINT/SIGTERM, then finalises the bag and
    prints the per-topic counts on stderr.  Returns the process exit code.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser().parse_args(remove_ros_args(['vs-ros'] + argv)[1:])
    meta = {}
    if args.target_points:
        try:
            pts = json.loads(args.target_points)
            if not all(len(p) == 3 for p in pts):
                raise ValueError('each point needs 3 coordinates')
        except (ValueError, TypeError) as exc:
            print(f'[vs_ros] --target-points: {exc}', file=sys.stderr)
            return 2
        meta[TARGET_POINTS_KEY] = json.dumps([[float(c) for c in p] for p in pts])
    if Path(args.bag).exists():
        print(f'[vs_ros] {args.bag} exists already, not overwriting', file=sys.stderr)
        return 2
    node = recorder = None
    code = 0
    # a Ctrl-C (or SIGTERM) during the set-up waits until the recorder exists, so that the
    # bag it has opened is finalised: otherwise the interrupt could land between the bag's
    # opening and `recorder = …` and leave an unfinalised file and no report (a soak failure;
    # the subscriptions are matched, hence visible to a publisher, before the constructor
    # returns).  Blocked before rclpy.init, so that rclpy's and the DDS threads started
    # meanwhile inherit the mask: the signal can then only come to this thread, once released.
    held = _hold_stop_signals()
    try:
        rclpy.init(args=['vs-ros'] + argv)
        node = Node(args.node_name)
        recorder = BagRecorder(node, args.bag, args.topics, args.storage,
                               timestamps=args.timestamps, metadata=meta,
                               flush_period=args.flush_period)
        node.get_logger().info(f'recording {len(args.topics or TOPICS)} topics to {args.bag}')
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        held = _release_stop_signals(held)     # a pending signal is delivered here
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (RecorderError, ValueError, FileExistsError) as exc:
        print(f'[vs_ros] record: {exc}', file=sys.stderr)
        code = 2
    finally:
        try:
            _release_stop_signals(held)
        except KeyboardInterrupt:           # pending since the set-up failed: stopping anyway
            pass
        if recorder is not None:
            try:
                counts = recorder.close()
                print(f'[vs_ros] wrote {args.bag}: ' + ', '.join(
                    f'{t} {n}' for t, n in counts.items()), file=sys.stderr)
            except RecorderError as exc:
                print(f'[vs_ros] record: {exc}', file=sys.stderr)
                code = 1
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(record_main())
