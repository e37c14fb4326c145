"""
RViz messages: :class:`core.sim.markers.MarkerSpec` → ``MarkerArray``; poses → ``nav_msgs/Path``.

``CameraPath`` keeps the last ``length`` camera poses (one per frame) and
builds the ``nav_msgs/Path`` of them.
"""

from __future__ import annotations

from collections import deque

from geometry_msgs.msg import Point
from nav_msgs.msg import Path
import numpy as np
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from .conversions import pose_to_msg


def spec_to_marker(spec, frame_id: str, stamp=None) -> Marker:
    """Return the ``visualization_msgs/Marker`` (ADD) of one :class:`MarkerSpec`."""
    m = Marker()
    m.header.frame_id = frame_id
    if stamp is not None:
        m.header.stamp = stamp
    m.ns = spec.ns
    m.id = int(spec.id)
    m.type = getattr(Marker, spec.type)
    m.action = Marker.ADD
    m.pose = pose_to_msg(spec.pose).pose
    m.scale.x, m.scale.y, m.scale.z = (float(s) for s in spec.scale)
    m.color = ColorRGBA(r=float(spec.rgba[0]), g=float(spec.rgba[1]), b=float(spec.rgba[2]),
                        a=float(spec.rgba[3]))
    m.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in spec.points]
    if spec.colours is not None:
        m.colors = [ColorRGBA(r=float(c[0]), g=float(c[1]), b=float(c[2]), a=float(c[3]))
                    for c in spec.colours]
    m.frame_locked = False
    return m


def specs_to_array(specs, frame_id: str, stamp=None, clear: bool = False) -> MarkerArray:
    """Return a ``MarkerArray`` of the specs (first a DELETEALL marker when ``clear``)."""
    arr = MarkerArray()
    if clear:
        d = Marker()
        d.header.frame_id = frame_id
        d.action = Marker.DELETEALL
        arr.markers.append(d)
    arr.markers += [spec_to_marker(s, frame_id, stamp) for s in specs]
    return arr


class CameraPath:
    """The camera's ``nav_msgs/Path``: one PoseStamped per frame, the newest ``length`` kept."""

    def __init__(self, frame_id: str, length: int):
        self.frame_id = frame_id
        self.poses: deque = deque(maxlen=int(length))

    def resize(self, length: int) -> None:
        """Keep at most ``length`` poses (the newest)."""
        self.poses = deque(self.poses, maxlen=int(length))

    def append(self, pose_msg) -> None:
        """Add the PoseStamped of one frame."""
        self.poses.append(pose_msg)

    def msg(self) -> Path:
        """Return the Path of the kept poses, stamped with the newest pose."""
        path = Path()
        path.header.frame_id = self.frame_id
        if self.poses:
            path.header.stamp = self.poses[-1].header.stamp
        path.poses = list(self.poses)
        return path


def path_positions(path: Path) -> np.ndarray:
    """Return the ``(N, 3)`` positions of a Path (for tests and tools)."""
    return np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z]
                     for p in path.poses]).reshape(-1, 3)
