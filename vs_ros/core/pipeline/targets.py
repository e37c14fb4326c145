"""
The scenario's target: what the simulator renders and what the features are made of.

One object, in the world frame (which is the target's own frame):

* ``points`` kinds — the J⊕ paper's square, the thesis Table 3.1 sets CS, CA,
  NS, NA, or custom points; rendered as dots;
* ``sphere`` — a sphere of radius R centred at the origin;
* ``cc_sphere`` / ``special_sphere`` — a sphere with two marks (thesis §3.4):
  P1 = (0, 0, −R) and P3 = P1 + (0, d, 0) on the tangent (CC), or
  P2 = R(0, −sin β, −cos β) (special).  The simulator's objects and the
  feature library's :class:`~vs_ros.core.features.marked_spheres.MarkedSphere`
  use this same frame (a test checks it);
* ``circle`` — a 3D circle (thesis §2.5) of radius R = ``target.radius``,
  centre ``target.center`` and unit normal ``target.normal`` in the object
  frame: a filled disc (``target.width`` = 0) or a ring of width w whose
  *outer* edge is that circle (drawn over R − w … R; the extractor fills the
  ring, so the measured region is the disc the circle bounds);
* ``lines`` — N straight lines (point + direction each, thesis §2.2), drawn as
  capsules of ``target.line_length`` × ``target.line_width``; the default is
  the four sides of a 0.4 m × 0.3 m rectangle whose drawn segments do not
  touch (each line is its own image blob, and a rectangle is not 90°-symmetric);
* ``polygon`` — a filled planar polygon (a planar region, thesis §2.4), vertices
  ``target.polygon`` in the object frame in boundary order; the default is an
  irregular non-convex pentagon in z = 0, with no symmetry, so that its
  moments fix all six DOF (:mod:`vs_ros.core.features.planar_regions`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..features.circles import Circle3D as CircleGeometry
from ..features.marked_spheres import MarkedSphere, MarkedSphereView
from ..params import ParameterError
from ..sim.scene import (CCSphere, Circle3D, Line3D, PointSet, Polygon3D, Scene, SpecialSphere,
                         Sphere)

POINT_KINDS = ('square', 'points', 'cs', 'ca', 'ns', 'na')
TARGET_TYPES = POINT_KINDS + ('sphere', 'cc_sphere', 'special_sphere', 'circle', 'lines',
                              'polygon')
#: the kind of each target type (what the extractor and the feature families dispatch on)
KIND_OF_TYPE = {**dict.fromkeys(POINT_KINDS, 'points'), 'sphere': 'sphere',
                'cc_sphere': 'marked_sphere', 'special_sphere': 'marked_sphere',
                'circle': 'circle', 'lines': 'lines', 'polygon': 'polygon'}
#: default ``target.lines``: the sides of a 0.4 m × 0.3 m rectangle in z = 0, anticlockwise
RECTANGLE_LINES = (0.0, -0.15, 0.0, 1.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 1.0, 0.0,
                   0.0, 0.15, 0.0, -1.0, 0.0, 0.0, -0.2, 0.0, 0.0, 0.0, -1.0, 0.0)
#: default ``target.polygon``: an irregular non-convex pentagon in z = 0 (m), about 26 × 21 cm
PENTAGON = (-0.12, -0.08, 0.0, 0.10, -0.10, 0.0, 0.14, 0.06, 0.0, -0.02, 0.0, 0.0,
            -0.06, 0.11, 0.0)


@dataclass
class Target:
    """A target model: its kind, simulator object and camera-frame geometry."""

    type: str  # noqa: A003 - the scenario's target.type
    scene_object: Any
    radius: float = 0.0
    marked: MarkedSphere | None = None
    circle: CircleGeometry | None = None
    polygon: np.ndarray | None = None

    @property
    def kind(self) -> str:
        """Return the target kind, e.g. ``'points'`` or ``'circle'`` (:data:`KIND_OF_TYPE`)."""
        return KIND_OF_TYPE[self.type]

    @property
    def points_o(self) -> np.ndarray:
        """Return the points (N, 3) of a point target (object frame)."""
        if self.kind != 'points':
            raise ValueError(f'a {self.type} target has no point set')
        return self.scene_object.points_o

    @property
    def n_points(self) -> int:
        """Return the number of points (point targets), marks (marked spheres) or 0."""
        if self.kind == 'points':
            return len(self.scene_object)
        return 2 if self.kind == 'marked_sphere' else 0

    @property
    def n_lines(self) -> int:
        """Return the number of lines (line targets) or 0."""
        return len(self.scene_object) if self.kind == 'lines' else 0

    def line_points(self, cTo: np.ndarray) -> np.ndarray:
        """
        Camera-frame ends ``(N, 2, 3)`` of the drawn segment of each line of a line target.

        The order of the two ends fixes the orientation of ``n1 = P_a × P_b``
        (:mod:`vs_ros.core.features.lines`).
        """
        if self.kind != 'lines':
            raise ValueError(f'a {self.type} target has no lines')
        E = np.stack([line.endpoints_o for line in self.scene_object])
        return E @ cTo[:3, :3].T + cTo[:3, 3]

    def camera_points(self, cTo: np.ndarray) -> np.ndarray:
        """``cP`` of the target's points (point targets) or marks (marked spheres)."""
        if self.kind == 'lines':
            raise ValueError('a line target has no point set (see line_points)')
        P = self.points_o if self.kind == 'points' else self.marked.marks
        return P @ cTo[:3, :3].T + cTo[:3, 3]

    def sphere_in_camera(self, cTo: np.ndarray) -> tuple[np.ndarray, float]:
        """``(cO, R)`` of a sphere target."""
        if self.kind == 'points':
            raise ValueError('a point target has no sphere')
        return cTo[:3, 3].copy(), self.radius

    def circle_in_camera(self, cTo: np.ndarray) -> CircleGeometry:
        """Return the circle of a circle target in the camera frame (feature library form)."""
        if self.circle is None:
            raise ValueError(f'a {self.type} target has no circle')
        return self.circle.transformed(cTo)

    def polygon_in_camera(self, cTo: np.ndarray) -> np.ndarray:
        """Return the vertices (N, 3) of a polygon target in the camera frame."""
        if self.polygon is None:
            raise ValueError(f'a {self.type} target has no polygon')
        return self.polygon @ cTo[:3, :3].T + cTo[:3, 3]

    def view(self, cTo: np.ndarray) -> MarkedSphereView:
        """Camera-frame geometry of a marked sphere (feature library form)."""
        if self.marked is None:
            raise ValueError(f'a {self.type} target has no marks')
        return self.marked.view(cTo)


def make_target(params: Mapping[str, Any]) -> Target:
    """Build the target named by ``target.*`` parameters."""
    kind = params['target.type']
    R = float(params['target.radius'])
    if kind == 'square':
        return Target(kind, PointSet.square(params['target.side']))
    if kind == 'points':
        flat = np.asarray(params['target.points'], dtype=float)
        if flat.size < 3 or flat.size % 3:
            raise ParameterError(f'target.points needs 3 values per point, got {flat.size}')
        return Target(kind, PointSet(flat.reshape(-1, 3)))
    if kind in ('cs', 'ca', 'ns', 'na'):
        return Target(kind, PointSet.table_3_1(kind.upper()))
    if kind == 'sphere':
        return Target(kind, Sphere(np.zeros(3), R), radius=R)
    if kind == 'cc_sphere':
        d = float(params['target.mark_distance']) or R / 2.0
        return Target(kind, CCSphere(R, tangent_length=d), radius=R,
                      marked=MarkedSphere.cc(R, d))
    if kind == 'special_sphere':
        beta = float(params['target.mark_angle'])
        return Target(kind, SpecialSphere(R, angle=beta), radius=R,
                      marked=MarkedSphere.special(R, beta))
    if kind == 'circle':
        return _circle_target(params, R)
    if kind == 'lines':
        return Target(kind, _line_scene(params))
    if kind == 'polygon':
        return _polygon_target(params)
    raise ParameterError(f'unknown target.type {kind!r}; expected one of {TARGET_TYPES}')


def _line_scene(params: Mapping[str, Any]) -> Scene:
    """Return the :class:`Line3D` objects of ``target.lines`` (6 values per line)."""
    flat = np.asarray(params['target.lines'], dtype=float)
    if flat.size < 6 or flat.size % 6 or not np.isfinite(flat).all():
        raise ParameterError('target.lines needs 6 finite values per line (point, direction), '
                             f'got {flat.size}')
    length, width = float(params['target.line_length']), float(params['target.line_width'])
    if not (length > 0 and width > 0):
        raise ParameterError('target.line_length and target.line_width must be > 0')
    try:
        return Scene([Line3D(v[:3], v[3:], length=length, width=width)
                      for v in flat.reshape(-1, 6)])
    except ValueError as exc:
        raise ParameterError(f'target.lines: {exc}') from None


def _circle_target(params: Mapping[str, Any], R: float) -> Target:
    """Return a filled disc (``target.width`` = 0) or a ring whose outer edge has radius R."""
    centre = np.asarray(params['target.center'], dtype=float)
    normal = np.asarray(params['target.normal'], dtype=float)
    w = float(params['target.width'])
    if centre.shape != (3,) or not np.isfinite(centre).all():
        raise ParameterError(f'target.center needs 3 finite values, got {centre.tolist()}')
    if normal.shape != (3,) or not np.isfinite(normal).all() or not np.linalg.norm(normal) > 0:
        raise ParameterError(f'target.normal needs 3 finite values, not all 0, got '
                             f'{normal.tolist()}')
    if not (np.isfinite(w) and 0.0 <= w < R):
        raise ParameterError(f'target.width must be in [0, target.radius) = [0, {R}) '
                             f'(0 = a filled disc), got {w}')
    if w == 0.0:
        scene = Circle3D(centre, normal, R, filled=True)
    else:
        scene = Circle3D(centre, normal, R - w / 2.0, width=w)
    return Target('circle', scene, radius=R, circle=CircleGeometry(centre, normal, R))


def _polygon_target(params: Mapping[str, Any]) -> Target:
    """Return the filled planar polygon of ``target.polygon`` (3 values per vertex)."""
    flat = np.asarray(params['target.polygon'], dtype=float)
    if flat.size < 9 or flat.size % 3 or not np.isfinite(flat).all():
        raise ParameterError('target.polygon needs >= 3 vertices of 3 finite values each, '
                             f'got {flat.size} values')
    V = flat.reshape(-1, 3)
    try:
        scene = Polygon3D(V)
    except ValueError as exc:
        raise ParameterError(f'target.polygon: {exc}') from None
    return Target('polygon', scene, polygon=V)
