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
  use this same frame (a test checks it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..features.marked_spheres import MarkedSphere, MarkedSphereView
from ..params import ParameterError
from ..sim.scene import CCSphere, PointSet, SpecialSphere, Sphere

POINT_KINDS = ('square', 'points', 'cs', 'ca', 'ns', 'na')
TARGET_TYPES = POINT_KINDS + ('sphere', 'cc_sphere', 'special_sphere')
#: the kind of each target type (what the extractor and the feature families dispatch on)
KIND_OF_TYPE = {**dict.fromkeys(POINT_KINDS, 'points'), 'sphere': 'sphere',
                'cc_sphere': 'marked_sphere', 'special_sphere': 'marked_sphere'}


@dataclass
class Target:
    """A target model: its kind, simulator object and camera-frame geometry."""

    type: str  # noqa: A003 - the scenario's target.type
    scene_object: Any
    radius: float = 0.0
    marked: MarkedSphere | None = None

    @property
    def kind(self) -> str:
        """``'points'``, ``'sphere'`` or ``'marked_sphere'`` (see :data:`KIND_OF_TYPE`)."""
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

    def camera_points(self, cTo: np.ndarray) -> np.ndarray:
        """``cP`` of the target's points (point targets) or marks (marked spheres)."""
        P = self.points_o if self.kind == 'points' else self.marked.marks
        return P @ cTo[:3, :3].T + cTo[:3, 3]

    def sphere_in_camera(self, cTo: np.ndarray) -> tuple[np.ndarray, float]:
        """``(cO, R)`` of a sphere target."""
        if self.kind == 'points':
            raise ValueError('a point target has no sphere')
        return cTo[:3, 3].copy(), self.radius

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
    raise ParameterError(f'unknown target.type {kind!r}; expected one of {TARGET_TYPES}')
