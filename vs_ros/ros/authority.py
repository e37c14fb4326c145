"""
One robot obeys one controller: watch a command or feature input for a second publisher.

Two loops started in one ROS graph without namespaces steer each other's
robot silently (issue 17).  A node that acts on an input (the simulator on
``cmd_twist``, the controller on ``features``) asks the ROS graph, before it
acts, how many publishers the input has; more than one is a conflict: the
node refuses to move and says who publishes, until only one is left or the
``allow_multiple_publishers`` parameter says several are intended.

``count_publishers`` reads rmw's graph cache (no network traffic); the names
are only looked up when the count changes.  A publisher that has not been
discovered yet cannot have delivered a message either: DDS delivers data only
to matched endpoints, and the graph cache learns about an endpoint from the
same discovery.
"""

from __future__ import annotations

import time

#: the name rmw gives an endpoint before its node's name has been discovered
UNKNOWN = '_NODE_NAME_UNKNOWN_'


class SinglePublisher:
    """The publishers of one input topic of ``node``; :meth:`conflict` says when they are > 1."""

    def __init__(self, node, topic: str):
        self.node = node
        self.topic = node.resolve_topic_name(topic)
        self._count = -1
        self._names: list[str] = []
        self._looked_up = -1e9

    def publishers(self) -> list[str]:
        """Return the names of the nodes publishing the topic (as the graph knows them)."""
        n = self.node.count_publishers(self.topic)
        now = time.monotonic()
        unknown = any(UNKNOWN in x for x in self._names)
        if n != self._count or (unknown and now - self._looked_up > 0.5):
            self._count, self._looked_up = n, now
            names = []
            for info in self.node.get_publishers_info_by_topic(self.topic):
                ns = info.node_namespace.rstrip('/')
                names.append(f'{ns}/{info.node_name}')
            self._names = sorted(names)
        return self._names

    def count(self) -> int:
        """Return the number of publishers (cheap: the graph cache)."""
        return self.node.count_publishers(self.topic)

    def conflict(self, allowed: bool) -> str | None:
        """Return an error naming the publishers when there are several, not allowed."""
        if allowed or self.count() <= 1:
            return None
        names = self.publishers()
        return (f'{len(names)} publishers on {self.topic} ({", ".join(names)}): refusing to '
                'move (one robot obeys one controller; allow_multiple_publishers: true '
                'if intended)')
