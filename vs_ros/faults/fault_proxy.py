"""
A seeded fault-injecting relay: subscribe one topic, republish to another, badly.

Put it between two nodes by remapping the upstream node's output (e.g. start
``spherical_features`` with ``-r features:=features_raw``) and relaying
``features_raw`` → ``features``.  Every message received is, in this order
and with the probabilities of :class:`FaultSpec` drawn from one seeded
``numpy`` generator (the same seed and input give the same faults):

1. dropped (``drop``), or everything dropped while ``pause`` is set (a dead
   or stalled upstream);
2. blanked (``blank``: every value NaN, for a JointState; an all-black image)
   or corrupted (``nan``: one value NaN/inf; ``garbage``: wrong length,
   renamed labels, wrong image step …);
3. delayed by a uniform ``[0, jitter]`` s (so messages can overtake each
   other), held back until the next message (``reorder``), and sent twice
   (``duplicate``, same header stamp).

Counters (:attr:`FaultRelay.stats`) say what was done.  The relay runs in the
executor of the node it is attached to (a 2 ms timer releases delayed
messages), so a test can host it in its own probe node and change
:attr:`FaultRelay.spec` while it runs; ``python -m vs_ros.faults.fault_proxy
--ros-args -p type:=sensor_msgs/msg/JointState -p in_topic:=features_raw
-p out_topic:=features -p drop:=0.3`` runs it as a process (every
:class:`FaultSpec` field is a parameter, changeable at run time).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import heapq
import itertools
import time

import numpy as np
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message

from ..bag.topics import message_class
from ..ros.qos import LATCHED, RELIABLE, SENSOR

QOS = {'reliable': RELIABLE, 'sensor': SENSOR, 'latched': LATCHED}


@dataclass
class FaultSpec:
    """What the relay does to the stream (probabilities per message, seconds)."""

    drop: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0
    jitter: float = 0.0
    nan: float = 0.0
    garbage: float = 0.0
    blank: bool = False
    pause: bool = False
    seed: int = 0

    def check(self) -> None:
        """Raise ValueError for probabilities outside [0, 1] or a negative jitter."""
        for name in ('drop', 'duplicate', 'reorder', 'nan', 'garbage'):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f'{name} must be in [0, 1], got {v}')
        if not self.jitter >= 0.0:
            raise ValueError(f'jitter must be >= 0, got {self.jitter}')


def copy_message(msg):
    """Deep copy of an rclpy message (through CDR, so no field is shared)."""
    return deserialize_message(serialize_message(msg), type(msg))


def blank_message(msg):
    """Return the message with its content lost: NaN values, a black image, a NaN twist."""
    name = type(msg).__name__
    if name == 'JointState':
        msg.position = [float('nan')] * len(msg.position)
        msg.velocity = [0.0] * len(msg.velocity)
        msg.effort = []
    elif name == 'Image':
        msg.data = bytes(len(msg.data))
    elif name in ('Twist', 'TwistStamped'):
        t = msg.twist if name == 'TwistStamped' else msg
        t.linear.x = float('nan')
    return msg


def corrupt_message(msg, rng: np.random.Generator, garbage: bool):
    """Corrupt one message: a NaN/inf value, or (``garbage``) a wrong layout."""
    name = type(msg).__name__
    if name == 'JointState':
        pos = list(msg.position)
        if not garbage and pos:
            pos[int(rng.integers(len(pos)))] = float(rng.choice([np.nan, np.inf, -np.inf]))
            msg.position = pos
            return msg
        how = int(rng.integers(4))
        if how == 0 and pos:                      # wrong length
            msg.position = pos[:-1]
        elif how == 1:                            # wrong labels
            msg.name = [f'x{i}' for i in range(len(msg.name))]
        elif how == 2 and len(msg.effort):        # wrong interaction-matrix size
            msg.effort = list(msg.effort)[:-6]
        else:                                     # huge values
            msg.position = [float(v) * 1e300 for v in pos]
        return msg
    if name == 'Image':
        if garbage:
            msg.step = max(int(msg.step) - 1, 0)
        else:
            msg.data = bytes(rng.integers(0, 256, len(msg.data), dtype=np.uint8))
        return msg
    if name in ('Twist', 'TwistStamped'):
        t = msg.twist if name == 'TwistStamped' else msg
        t.angular.z = float('inf') if garbage else float('nan')
    return msg


class FaultRelay:
    """Relay ``in_topic`` → ``out_topic`` of ``msg_type`` on ``node`` with faults."""

    def __init__(self, node: Node, msg_type, in_topic: str, out_topic: str, qos=RELIABLE,
                 spec: FaultSpec | None = None):
        """Subscribe and advertise on ``node`` (spun by the caller's executor)."""
        self.node = node
        self.spec = spec or FaultSpec()
        self.spec.check()
        self.rng = np.random.default_rng(self.spec.seed)
        self.stats = dict.fromkeys(('received', 'sent', 'dropped', 'blanked', 'corrupted',
                                    'duplicated', 'reordered', 'delayed'), 0)
        self._heap: list = []
        self._seq = itertools.count()
        self._held = None
        self.pub = node.create_publisher(msg_type, out_topic, qos)
        self.sub = node.create_subscription(msg_type, in_topic, self._on_msg, qos)
        self.timer = node.create_timer(0.002, self._release)

    def reseed(self, seed: int) -> None:
        """Restart the random stream (the same seed gives the same faults)."""
        self.spec.seed = int(seed)
        self.rng = np.random.default_rng(self.spec.seed)

    def _on_msg(self, msg) -> None:
        s, r, st = self.spec, self.rng, self.stats
        st['received'] += 1
        # draw every decision so the random stream does not depend on the spec's zeros
        u_drop, u_nan, u_garbage, u_dup, u_reorder, u_delay = r.random(6)
        if s.pause or u_drop < s.drop:
            st['dropped'] += 1
            return
        if s.blank:
            msg = blank_message(msg)
            st['blanked'] += 1
        elif u_garbage < s.garbage or u_nan < s.nan:
            msg = corrupt_message(msg, r, garbage=u_garbage < s.garbage)
            st['corrupted'] += 1
        copies = [msg]
        if u_dup < s.duplicate:
            copies.append(copy_message(msg))
            st['duplicated'] += 1
        if self._held is not None:          # the held message goes after this one
            copies.append(self._held)
            self._held = None
        elif u_reorder < s.reorder:
            self._held = copies.pop(0)
            st['reordered'] += 1
        delay = u_delay * s.jitter
        if delay > 0:
            st['delayed'] += 1
        due = time.monotonic() + delay
        for m in copies:
            heapq.heappush(self._heap, (due, next(self._seq), m))
        if delay <= 0:
            self._release()

    def _release(self) -> None:
        now = time.monotonic()
        while self._heap and self._heap[0][0] <= now:
            _, _, m = heapq.heappop(self._heap)
            self.pub.publish(m)
            self.stats['sent'] += 1

    def destroy(self) -> None:
        """Remove the relay's subscription, publisher and timer from the node."""
        self.node.destroy_timer(self.timer)
        self.node.destroy_subscription(self.sub)
        self.node.destroy_publisher(self.pub)


class FaultProxyNode(Node):
    """The relay as a node; every :class:`FaultSpec` field is a live parameter."""

    def __init__(self, **kwargs):
        super().__init__('fault_proxy', **kwargs)
        msgtype = self.declare_parameter('type', 'sensor_msgs/msg/JointState').value
        in_topic = self.declare_parameter('in_topic', 'features_raw').value
        out_topic = self.declare_parameter('out_topic', 'features').value
        qos = self.declare_parameter('qos', 'reliable').value
        if qos not in QOS:
            raise ValueError(f'qos must be one of {sorted(QOS)}, got {qos!r}')
        spec = FaultSpec(**{f.name: self.declare_parameter(f.name, f.default).value
                            for f in fields(FaultSpec)})
        self.relay = FaultRelay(self, message_class(msgtype), in_topic, out_topic, QOS[qos],
                                spec)
        self.add_on_set_parameters_callback(self._on_set)
        self.get_logger().info(f'fault proxy {in_topic} → {out_topic}: {spec}')

    def _on_set(self, params):
        from rcl_interfaces.msg import SetParametersResult
        names = {f.name: f.type for f in fields(FaultSpec)}
        new = FaultSpec(**vars(self.relay.spec))
        for p in params:
            if p.name in names:
                setattr(new, p.name, p.value)
        try:
            new.check()
        except (TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        reseed = new.seed != self.relay.spec.seed
        self.relay.spec = new
        if reseed:
            self.relay.reseed(new.seed)
        return SetParametersResult(successful=True)


def main(args=None) -> int:
    """Entry point: ``python -m vs_ros.faults.fault_proxy --ros-args -p …``."""
    from ..nodes.runtime import main_for
    return main_for(FaultProxyNode, args=args)


if __name__ == '__main__':
    raise SystemExit(main())
