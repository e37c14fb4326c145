"""
RViz messages: :class:`core.sim.markers.MarkerSpec` → ``MarkerArray``; poses → ``nav_msgs/Path``.

``CameraPath`` keeps the last ``length`` camera poses (one per frame that
moved the camera) and builds the ``nav_msgs/Path`` of them.
"""

from __future__ import annotations

from collections import deque
import math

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


def pose_step(a, b) -> tuple[float, float]:
    """Return the distance (m) and the rotation angle (rad) between two ``Pose`` messages."""
    pa, pb, qa, qb = a.position, b.position, a.orientation, b.orientation
    d = math.sqrt((pa.x - pb.x) ** 2 + (pa.y - pb.y) ** 2 + (pa.z - pb.z) ** 2)
    dot = abs(qa.x * qb.x + qa.y * qb.y + qa.z * qb.z + qa.w * qb.w)
    return d, 2.0 * math.acos(min(1.0, dot))


class CameraPath:
    """
    The camera's ``nav_msgs/Path``: the newest ``length`` poses where the camera moved.

    A pose is kept only when it is more than ``min_step`` (m, or rad of
    rotation) from the last one kept: the path records motion, not frames, so
    a converged loop does not fill it with copies of its final pose.
    """

    def __init__(self, frame_id: str, length: int, min_step: float = 0.0):
        self.frame_id = frame_id
        self.poses: deque = deque(maxlen=int(length))
        self.min_step = float(min_step)

    def resize(self, length: int) -> None:
        """Keep at most ``length`` poses (the newest)."""
        self.poses = deque(self.poses, maxlen=int(length))

    def append(self, pose_msg) -> bool:
        """Add the PoseStamped of one frame if the camera moved; return True if added."""
        if self.poses and self.min_step > 0:
            d, angle = pose_step(self.poses[-1].pose, pose_msg.pose)
            if d <= self.min_step and angle <= self.min_step:
                return False
        self.poses.append(pose_msg)
        return True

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
