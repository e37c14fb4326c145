"""
RViz pictures of the simulated world: the target model, the camera frustum.

Pure data (no ROS): each function returns :class:`MarkerSpec` records —
one per RViz marker, with the ``visualization_msgs/Marker`` type name, a
pose (4×4, in the world frame, which is the target's own frame), a scale,
an RGBA colour and the marker's points in its own frame — that
:mod:`vs_ros.ros.markers` turns into a ``MarkerArray``.

The pieces here know no target kind: each kind's ``view.markers``
(``kinds/<kind>/view.py``) builds its specs from them, and the registry's
:func:`vs_ros.core.kinds.target_markers` dispatches on the kind.  The pose of
a marker is the pose of the object it shows: a sphere's marker sits at its
centre, a circle's at its centre with z along its normal; point sets, lines
and polygons are given in the target frame (identity pose).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry.vectors import cross

#: marker colours (RGBA, 0..1)
TARGET_RGBA = (0.95, 0.95, 0.95, 1.0)
MARK_RGBA = (1.0, 0.35, 0.1, 1.0)
SPHERE_RGBA = (0.63, 0.63, 0.63, 0.8)
FRUSTUM_RGBA = (0.1, 0.8, 1.0, 1.0)
DESIRED_FRUSTUM_RGBA = (1.0, 0.0, 1.0, 1.0)
#: drawn width of outlines (m)
OUTLINE_WIDTH = 0.005


@dataclass
class MarkerSpec:
    """
    One RViz marker, as ``visualization_msgs/Marker`` describes it.

    ``type`` is the Marker type name (``SPHERE_LIST``, ``SPHERE``,
    ``LINE_LIST``, ``LINE_STRIP``, ``TRIANGLE_LIST``, ``CUBE``); ``ns`` and
    ``id`` name it; ``pose`` is 4×4 in the world frame, ``scale`` (3,),
    ``rgba`` its colour, ``points`` ``(N, 3)`` in the marker frame and
    ``colours`` ``(N, 4)`` per point (or None).
    """

    type: str  # noqa: A003 - the Marker type name
    ns: str
    id: int  # noqa: A003 - the Marker id
    pose: np.ndarray = field(default_factory=lambda: np.eye(4))
    scale: tuple = (1.0, 1.0, 1.0)
    rgba: tuple = TARGET_RGBA
    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    colours: np.ndarray | None = None

    def __post_init__(self):
        """Check the pose and the points."""
        self.pose = np.asarray(self.pose, dtype=float)
        self.points = np.asarray(self.points, dtype=float).reshape(-1, 3)
        if self.pose.shape != (4, 4) or not np.isfinite(self.pose).all():
            raise ValueError(f'marker pose must be a finite 4x4, got {self.pose.shape}')
        if not np.isfinite(self.points).all():
            raise ValueError('marker points must be finite')
        if self.colours is not None:
            self.colours = np.asarray(self.colours, dtype=float).reshape(-1, 4)
            if len(self.colours) != len(self.points):
                raise ValueError(f'{len(self.colours)} colours for {len(self.points)} points')


def frame_with_z(origin, z) -> np.ndarray:
    """Return a pose at ``origin`` whose z axis is the unit vector of ``z``."""
    k = np.asarray(z, dtype=float)
    k = k / np.linalg.norm(k)
    a = cross(k, [1.0, 0.0, 0.0])
    if np.linalg.norm(a) < 1e-6:
        a = cross(k, [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([cross(a, k), a, k])
    T[:3, 3] = origin
    return T


def ring_points(radius: float, n: int = 72) -> np.ndarray:
    """Return a closed ring ``(n + 1, 3)`` of radius ``radius`` in the plane z = 0."""
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)
    return np.column_stack([radius * np.cos(t), radius * np.sin(t), np.zeros(n + 1)])


def triangulate(V: np.ndarray) -> np.ndarray:
    """
    Triangles ``(M, 3)`` (vertex indices) of a simple planar polygon ``V`` (N, 3), by ear clipping.

    Works for non-convex polygons in either orientation; raises ValueError
    for a degenerate one.
    """
    V = np.asarray(V, dtype=float)
    n = len(V)
    normal = np.zeros(3)
    for i in range(n):                     # Newell's normal: orientation of the boundary
        normal += cross(V[i], V[(i + 1) % n])
    if not np.linalg.norm(normal) > 1e-12:
        raise ValueError('degenerate polygon')
    normal /= np.linalg.norm(normal)
    idx = list(range(n))
    tris = []

    def inside(p, a, b, c):
        return all(cross(q - p0, p - p0) @ normal >= -1e-12
                   for p0, q in ((a, b), (b, c), (c, a)))
    guard = 0
    while len(idx) > 3 and guard < 10 * n * n:
        guard += 1
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = V[i0], V[i1], V[i2]
            if cross(b - a, c - b) @ normal <= 1e-12:
                continue                     # reflex or flat corner: not an ear
            if any(inside(V[j], a, b, c) for j in idx if j not in (i0, i1, i2)):
                continue
            tris.append((i0, i1, i2))
            idx.pop(k)
            break
        else:
            raise ValueError('polygon could not be triangulated (not simple?)')
    tris.append(tuple(idx))
    return np.array(tris, dtype=int)


def sphere_marker(centre, R: float) -> MarkerSpec:
    """Return a SPHERE marker posed at ``centre``, scaled to the diameter ``2R``."""
    T = np.eye(4)
    T[:3, 3] = centre
    return MarkerSpec('SPHERE', 'target', 0, T, (2 * R, 2 * R, 2 * R), SPHERE_RGBA)


def frustum_points(camera, depth: float, per_side: int = 8) -> np.ndarray:
    """
    Camera-frame segments ``(2M, 3)`` (pairs) of the frustum: apex→corners, then the border.

    The image border is lifted to rays (:meth:`CameraModel.lift`, any
    central camera) and drawn at distance ``depth`` from the centre; pixels
    the camera cannot lift are left out.
    """
    if not (np.isfinite(depth) and depth > 0):
        raise ValueError(f'frustum depth must be > 0, got {depth}')
    w, h = camera.intrinsics.width, camera.intrinsics.height
    corners = np.array([[0.0, 0.0], [w - 1.0, 0.0], [w - 1.0, h - 1.0], [0.0, h - 1.0]])
    t = np.linspace(0.0, 1.0, per_side + 1)[:-1, None]
    border = np.concatenate([(1 - t) * corners[i] + t * corners[(i + 1) % 4] for i in range(4)])
    border = np.vstack([border, border[:1]])

    def rays(uv):
        with np.errstate(all='ignore'):
            r = np.asarray(camera.lift(uv), dtype=float)
        return depth * r

    C, B = rays(corners), rays(border)
    segs = [np.zeros(3) if k % 2 == 0 else C[k // 2] for k in range(8)]
    pairs = [np.stack(segs[i:i + 2]) for i in range(0, 8, 2)]
    pairs += [np.stack([B[i], B[i + 1]]) for i in range(len(B) - 1)]
    pairs = [p for p in pairs if np.isfinite(p).all()]
    return np.concatenate(pairs) if pairs else np.zeros((0, 3))


def frustum_marker(camera, oTc: np.ndarray, depth: float, ns: str = 'camera',
                   rgba=FRUSTUM_RGBA) -> MarkerSpec:
    """
    Return the camera frustum at pose ``oTc`` as a world-frame LINE_LIST (pose = ``oTc``).

    ``ns='desired_camera'`` with :data:`DESIRED_FRUSTUM_RGBA` shows the goal pose.
    """
    return MarkerSpec('LINE_LIST', ns, 0, oTc, (0.004, 1.0, 1.0), rgba,
                      frustum_points(camera, depth))
