"""
Republish recorded topics (by default the camera) so the vision/control chain re-runs.

:func:`replay_bag` reads the serialized messages of the chosen topics and
publishes the bytes unchanged — the original header stamps, frame ids and
pixels — on the same *relative* names resolved in the replaying node's
namespace, with the vs_ros QoS of each topic.  Pacing follows the bag
timestamps divided by ``rate`` (``math.inf``: as fast as possible) on a
monotonic clock.

An unfinished recording (recorder killed, file cut short) is replayed up to
its last complete chunk (:mod:`vs_ros.bag.salvage`); ``on_salvage`` (default:
the node's logger) is told what was salvaged before the first message.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import sys
import threading
import time

import rclpy
from rclpy.node import Node
from rclpy.utilities import remove_ros_args

from . import topics as T
from .reader import BagError, find_topic, open_reader
from .salvage import SalvageReader
from ..ros.qos import LATCHED, RELIABLE, SENSOR

_PROFILES = {'sensor': SENSOR, 'reliable': RELIABLE, 'latched': LATCHED}
DEFAULT_TOPICS = (T.IMAGE, T.CAMERA_INFO)


def _wait_subscribers(pubs, count: int, timeout: float, stop) -> None:
    deadline = time.monotonic() + timeout
    while any(p.get_subscription_count() < count for p in pubs):
        if time.monotonic() > deadline:
            short = [p.topic_name for p in pubs if p.get_subscription_count() < count]
            raise TimeoutError(f'fewer than {count} subscribers on {short} after {timeout} s')
        if stop is not None and stop.wait(0.01):
            return
        time.sleep(0.01)


def replay_bag(node: Node, path, topics=DEFAULT_TOPICS, rate: float = 1.0, *,
               namespace: str | None = None, wait_for_subscribers: int = 0,
               timeout: float = 10.0, stop: threading.Event | None = None,
               on_salvage=None) -> dict[str, int]:
    """
    Publish the recorded ``topics`` (relative names) of the bag; return counts per topic.

    ``namespace``: which bag namespace to take the topics from (see
    :func:`vs_ros.bag.reader.find_topic`).  ``wait_for_subscribers``: wait
    (up to ``timeout`` s) until every publisher has that many matched
    subscriptions before the first message.  ``stop``: an event that ends
    the replay early.  ``on_salvage(text)``: called with the salvage summary
    when the bag was not finalised.  Blocks until done; the node need not be
    spinning.
    """
    if not (rate > 0):
        raise ValueError(f'rate must be > 0 (math.inf = no pacing), got {rate}')
    if isinstance(topics, str):
        topics = (topics,)
    if not topics:
        raise ValueError('no topics to replay')
    with open_reader(path) as reader:
        if isinstance(reader, SalvageReader) and not reader.report.complete:
            (on_salvage or node.get_logger().warning)(reader.report.summary())
        names = {c.topic for c in reader.connections}
        chosen: dict[str, str] = {}
        for rel in topics:
            bag_name = find_topic(names, rel, namespace)
            if bag_name is None:
                raise BagError(f'{path}: no {rel} topic to replay (bag topics: {sorted(names)})')
            chosen[bag_name] = rel
        conns = [c for c in reader.connections if c.topic in chosen]
        pubs, counts = {}, {}
        for c in conns:
            rel = chosen[c.topic]
            if rel in pubs:
                if pubs[rel][1] != c.msgtype:
                    raise BagError(f'{c.topic} has several types in the bag')
                continue
            spec = T.TOPICS.get(rel)
            qos = _PROFILES[spec.qos] if spec is not None else RELIABLE
            pubs[rel] = (node.create_publisher(T.message_class(c.msgtype), rel, qos), c.msgtype)
            counts[rel] = 0
        try:
            _wait_subscribers([p for p, _ in pubs.values()], wait_for_subscribers, timeout, stop)
            start = t_first = None
            for conn, t_ns, raw in reader.messages(connections=conns):
                if stop is not None and stop.is_set():
                    break
                if start is None:
                    start, t_first = time.monotonic(), t_ns
                elif math.isfinite(rate):
                    delay = start + (t_ns - t_first) * 1e-9 / rate - time.monotonic()
                    if delay > 0:
                        if stop is not None:
                            if stop.wait(delay):
                                break
                        else:
                            time.sleep(delay)
                rel = chosen[conn.topic]
                pubs[rel][0].publish(bytes(raw))
                counts[rel] += 1
        finally:
            for pub, _ in pubs.values():
                node.destroy_publisher(pub)
    return counts


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='vs-ros replay',
                                description='Republish recorded camera topics of a bag.')
    p.add_argument('bag', help='bag directory')
    p.add_argument('--topics', nargs='+', default=list(DEFAULT_TOPICS), metavar='TOPIC')
    p.add_argument('--rate', type=float, default=1.0, help='speed factor (inf: no pacing)')
    p.add_argument('--bag-namespace', default=None,
                   help='namespace of the topics inside the bag when it holds several')
    p.add_argument('--wait-subscribers', type=int, default=0, metavar='N',
                   help='wait until each topic has N subscribers before starting')
    p.add_argument('--timeout', type=float, default=30.0)
    p.add_argument('--node-name', default='vs_ros_replay')
    return p


def replay_main(argv: list[str] | None = None) -> int:
    """Run ``vs-ros replay <bag> [options] [--ros-args ...]``; ``argv`` excludes the program."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser().parse_args(remove_ros_args(['vs-ros'] + argv)[1:])
    if not Path(args.bag).exists():
        print(f'[vs_ros] replay: no bag at {args.bag}', file=sys.stderr)
        return 2
    rclpy.init(args=['vs-ros'] + argv)
    node = None
    try:
        node = Node(args.node_name)
        counts = replay_bag(node, args.bag, args.topics, args.rate,
                            namespace=args.bag_namespace,
                            wait_for_subscribers=args.wait_subscribers, timeout=args.timeout,
                            on_salvage=lambda text: print(f'[vs_ros] replay: {text}',
                                                          file=sys.stderr))
        print('[vs_ros] replayed ' + ', '.join(f'{t} {n}' for t, n in counts.items()),
              file=sys.stderr)
        return 0
    except (BagError, ValueError, FileNotFoundError, TimeoutError) as exc:
        print(f'[vs_ros] replay: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        if rclpy.ok():
            rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(replay_main())
