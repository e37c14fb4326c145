"""
The DDS tests' one synchronisation helper: a probe node spun in a thread, and waits on events.

Every DDS test waits for an event, never for a fixed time: discovery here takes
~0.3 s, sometimes ~2.5 s, and longer on a loaded machine.

* :meth:`Probe.wait_for` -- a condition on what the probe received (re-checked
  on every message);
* :meth:`Probe.wait_matched` -- a publisher matched by ``n`` readers (before
  publishing to a node) or a subscription matched to ``n`` writers;
* :meth:`Probe.wait_heard` -- the probe's subscriptions matched to the nodes'
  publishers (before starting what publishes only a few messages);
* :meth:`Probe.call` -- a service call that survives the ``wait_for_service``
  race (:mod:`vs_ros.ros.service_call`);
* :func:`wait_until` -- any other condition (a node's log, a file, a counter).
"""

from __future__ import annotations

import threading
import time
import weakref

import rclpy
from rclpy.executors import SingleThreadedExecutor

from vs_ros.ros.service_call import call_service, ServiceCallError

#: how often :func:`wait_until` re-checks a condition that no message signals (s)
POLL = 0.01


def wait_until(pred, timeout: float, what: str | None = None) -> bool:
    """
    Poll ``pred()`` until it is true; return True, or at ``timeout`` s False.

    With ``what``, a timeout raises ``AssertionError('timed out … waiting for <what>')``.
    """
    deadline = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > deadline:
            if what is not None:
                raise AssertionError(f'timed out after {timeout:g} s waiting for {what}')
            return False
        time.sleep(POLL)
    return True


#: the probes not closed yet (test/conftest.py closes those a test module leaves open)
OPEN_PROBES: 'weakref.WeakSet[Probe]' = weakref.WeakSet()


class Probe:
    """Subscribes to topics and keeps ``(receive_time, msg)`` lists; waits on conditions."""

    def __init__(self, name: str = 'vs_ros_test_probe'):
        OPEN_PROBES.add(self)
        self.name = name
        self.context = rclpy.context.Context()
        rclpy.init(args=[], context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.received: dict[str, list] = {}
        self.subscriptions: dict[str, object] = {}
        self._lock = threading.RLock()
        self._cv = threading.Condition(self._lock)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        #: what stopped the spinning thread, if anything did (raised by the waits)
        self.error: BaseException | None = None
        #: publishers to destroy between two spins: ``(publisher, done event)``
        self._to_destroy: list = []
        self._thread.start()

    def _spin(self):
        try:
            while self._running and self.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
                with self._lock:
                    doomed, self._to_destroy = self._to_destroy, []
                for pub, done in doomed:
                    self.node.destroy_publisher(pub)
                    done.set()
        except BaseException as exc:  # noqa: B036 - reported by the waits, not lost
            if self._running:
                self.error = exc
                with self._cv:
                    self._cv.notify_all()

    def destroy_publisher(self, pub, timeout: float = 10.0) -> None:
        """
        Destroy one of the probe's publishers in the spinning thread, between two spins.

        Destroyed from the test's thread while the executor waited on the publisher's
        matched-event handler, it made the executor raise ``InvalidHandle`` ("destruction was
        requested") and the probe stopped receiving (a soak failure of the isolation test).
        """
        done = threading.Event()
        with self._lock:
            self._to_destroy.append((pub, done))
        if not done.wait(timeout):
            self._check()
            raise AssertionError(f'the probe did not destroy its publisher within {timeout:g} s')

    def _check(self):
        if self.error is not None:
            raise AssertionError(f'the probe stopped receiving: its executor raised '
                                 f'{self.error!r}')

    def subscribe(self, msg_type, topic: str, qos):
        """Record every message on ``topic``."""
        self.received.setdefault(topic, [])

        def cb(msg, topic=topic):
            with self._cv:
                self.received[topic].append((time.monotonic(), msg))
                self._cv.notify_all()
        sub = self.node.create_subscription(msg_type, topic, cb, qos)
        self.subscriptions[topic] = sub
        return sub

    def messages(self, topic: str) -> list:
        """Copy of what arrived on ``topic``."""
        with self._lock:
            return list(self.received.get(topic, []))

    def wait_for(self, predicate, timeout: float) -> bool:
        """Block until ``predicate(self)`` is true (re-checked on every message) or timeout."""
        deadline = time.monotonic() + timeout
        with self._cv:
            while not predicate(self):
                self._check()
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._cv.wait(min(left, 0.1))
        return True

    def wait_matched(self, endpoint, n: int = 1, timeout: float = 60.0) -> bool:
        """
        Wait until a publisher has ``n`` matched readers, or a subscription ``n`` writers.

        Publish to a node only once its reader is matched: a message sent before
        is lost (volatile QoS), and discovery can take seconds.
        """
        count = (endpoint.get_subscription_count if hasattr(endpoint, 'get_subscription_count')
                 else endpoint.get_publisher_count)
        return self.wait_for(lambda p: count() >= n, timeout)

    def wait_heard(self, *topics: str, timeout: float = 60.0) -> bool:
        """Wait until the probe's subscription to each of ``topics`` has matched a publisher."""
        subs = [self.subscriptions[t] for t in topics]
        return self.wait_for(lambda p: all(s.get_publisher_count() > 0 for s in subs), timeout)

    def call(self, client, request, timeout: float = 30.0, info=None):
        """
        Call a service (re-sending the request until it is answered) and return the response.

        Fails with an ``AssertionError`` naming the service (and ``info()``, e.g.
        the node's log) when no response arrives within ``timeout`` s.
        """
        try:
            return call_service(client, request, timeout)
        except ServiceCallError as exc:
            raise AssertionError(f'{exc}' + (f'\n{info()}' if info else '')) from None

    def close(self):
        """Stop spinning and shut the context down (once)."""
        if self not in OPEN_PROBES:
            return
        OPEN_PROBES.discard(self)
        self._running = False
        self._thread.join(timeout=5)
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
