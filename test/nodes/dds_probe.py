"""A test-side rclpy node that records what the vs_ros nodes publish (spun in a thread)."""

from __future__ import annotations

import threading
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor


class Probe:
    """Subscribes to topics and keeps ``(receive_time, msg)`` lists; waits on conditions."""

    def __init__(self, name: str = 'vs_ros_test_probe'):
        self.context = rclpy.context.Context()
        rclpy.init(args=[], context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.received: dict[str, list] = {}
        self._lock = threading.RLock()
        self._cv = threading.Condition(self._lock)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self):
        while self._running and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def subscribe(self, msg_type, topic: str, qos):
        """Record every message on ``topic``."""
        self.received.setdefault(topic, [])

        def cb(msg, topic=topic):
            with self._cv:
                self.received[topic].append((time.monotonic(), msg))
                self._cv.notify_all()
        return self.node.create_subscription(msg_type, topic, cb, qos)

    def messages(self, topic: str) -> list:
        """Copy of what arrived on ``topic``."""
        with self._lock:
            return list(self.received.get(topic, []))

    def wait_for(self, predicate, timeout: float) -> bool:
        """Block until ``predicate(self)`` is true (re-checked on every message) or timeout."""
        deadline = time.monotonic() + timeout
        with self._cv:
            while not predicate(self):
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._cv.wait(min(left, 0.1))
        return True

    def close(self):
        """Stop spinning and shut the context down."""
        self._running = False
        self._thread.join(timeout=5)
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
