"""
The scenario's target model: what the simulator renders and what the features are made of.

One object, in the world frame (which is the target's own frame), built by its
kind's package (:mod:`vs_ros.core.kinds`) from the ``target.*`` parameters:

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
from typing import Any

import numpy as np

from ...features.circles import Circle3D as CircleGeometry
from ...features.marked_spheres import MarkedSphere, MarkedSphereView


#: kinds whose scene object is a set of points (dots; the corners of tags)
_POINT_LIKE = ('points', 'tags')


@dataclass
class Target:
    """A target model: its kind, simulator object and camera-frame geometry."""

    #: the target kind (what the extractor and the feature families dispatch on)
    kind: str
    type: str  # noqa: A003 - the scenario's target.type
    scene_object: Any
    radius: float = 0.0
    marked: MarkedSphere | None = None
    circle: CircleGeometry | None = None
    polygon: np.ndarray | None = None

    @property
    def points_o(self) -> np.ndarray:
        """Return the points (N, 3) of a point target or a tag target's corners (object frame)."""
        if self.kind not in _POINT_LIKE:
            raise ValueError(f'a {self.type} target has no point set')
        return self.scene_object.points_o

    @property
    def n_points(self) -> int:
        """Return the number of points (point targets), marks (marked spheres) or 0."""
        if self.kind in _POINT_LIKE:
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
        P = self.points_o if self.kind in _POINT_LIKE else self.marked.marks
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
