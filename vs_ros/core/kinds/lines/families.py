"""
Line feature families bound to a target: N lines, one 2-component chart each.

Every family stacks, for each line ``i`` of a ``lines`` target, a chart of its
oriented interpretation-plane normal ``n1`` (thesis §2.2,
:mod:`vs_ros.core.features.lines`): ``line_spherical`` ``(φ, θ)`` (2.33–2.34),
``line_spherical_cartesian`` ``(φx, φy)`` (2.35–2.36), ``line_rho_theta``
``(ρ, θ)`` (2.26, 2.28; perspective only, it is the image line) and
``line_k3k4`` ``(k3, k4)`` (2.31).  ``n1`` comes from the two image points of
each line (:mod:`.extraction`) lifted to the sphere, ``n1 = p_a × p_b``.

The interaction matrix needs one 3D quantity per line, ``n2/d2 = −c/‖c‖²``
(``c`` the foot of the perpendicular from the centre to the line), taken
from an estimated line:

* ``ground_truth`` — the true line (simulator pose);
* ``constant`` — the line analogue of the constant depth ``|P̂z|`` (§3.1.2):
  the line is assumed to lie in the fronto-parallel plane ``Z =
  depth.constant``, i.e. it is the intersection of the measured
  interpretation plane ``n1`` with that plane;
* ``desired`` — the line at the desired pose, scaled by ``depth.scale``
  (``ĉ = k c*``, like ``|P̂| = k|P*|`` for points).
"""

from __future__ import annotations

import numpy as np

from .extraction import measured_lines
from ..base.family import ControlFamily
from ...features import lines as flines
from ...features.base import Feature, FeatureError, SingularConfiguration
from ...features.points import SINGULAR_TOLERANCE

#: line families (thesis §2.2)
LINE_FAMILIES = ('line_spherical', 'line_spherical_cartesian', 'line_rho_theta', 'line_k3k4')

CHARTS = {'line_spherical': flines.LineSpherical,
          'line_spherical_cartesian': flines.LineSphericalCartesian,
          'line_rho_theta': flines.LineRhoTheta, 'line_k3k4': flines.LineK3K4}


class LineSet(Feature):
    """``N`` lines, each as the 2-component chart ``chart`` of its normal, stacked."""

    def __init__(self, chart: flines._LineFeature, n: int):
        if n < 1:
            raise ValueError('a line set needs at least one line')
        self.chart = chart
        self.n = int(n)
        self.name = chart.name
        self.cameras = chart.cameras

    def labels(self) -> tuple[str, ...]:
        """Return ``l{i}.{component}`` for every line."""
        return tuple(f'l{i}.{c}' for i in range(self.n) for c in self.chart.labels())

    def angular(self) -> np.ndarray:
        """Tile the chart's angular mask."""
        return np.tile(np.asarray(self.chart.angular(), dtype=bool), self.n)

    def from_normals(self, n1: np.ndarray) -> np.ndarray:
        """Stacked ``s`` from the oriented normals ``(N, 3)``."""
        return np.concatenate([self.chart.from_normal(n) for n in n1])

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """Stacked ``s`` from two camera-frame points per line ``(N, 2, 3)``."""
        return np.concatenate([self.chart.from_geometry(Pi) for Pi in self._lines(P)])

    def interaction_matrix(self, s: np.ndarray, lines: np.ndarray) -> np.ndarray:
        """Stacked ``L`` (2N × 6) for the estimated lines ``(N, 2, 3)`` (thesis 2.28–2.36)."""
        s = np.asarray(s, dtype=float).reshape(self.n, 2)
        return np.vstack([self.chart.interaction_matrix(si, Pi)
                          for si, Pi in zip(s, self._lines(lines))])

    def _lines(self, P) -> np.ndarray:
        P = np.asarray(P, dtype=float)
        if P.shape != (self.n, 2, 3):
            raise FeatureError(f'expected {self.n} lines as (N, 2, 3) points, got {P.shape}')
        return P


def constant_depth_line(n1: np.ndarray, Z: float) -> np.ndarray:
    """
    Two points ``(2, 3)`` of the line where the plane ``n1·P = 0`` cuts the plane ``Z``.

    The foot is ``c = (−n1z Z (n1x, n1y)/(n1x² + n1y²), Z)``, the direction ``n1 × e_z``.
    """
    r2 = n1[0] ** 2 + n1[1] ** 2
    if r2 < SINGULAR_TOLERANCE ** 2:
        raise SingularConfiguration('the interpretation plane is parallel to the image: '
                                    'no line at a constant depth')
    c = np.array([-n1[2] * Z * n1[0] / r2, -n1[2] * Z * n1[1] / r2, Z])
    u = np.array([n1[1], -n1[0], 0.0]) / np.sqrt(r2)
    return np.stack([c, c + u])


class LineControlFamily(ControlFamily):
    """Line families (thesis §2.2): one chart of ``n1`` per target line; see the docstring."""

    kind = 'lines'
    names = LINE_FAMILIES
    perspective_only = ('line_rho_theta',)

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        self._feature = LineSet(CHARTS[name](), target.n_lines)
        self._P_star: np.ndarray | None = None

    @property
    def feature(self) -> Feature:
        """Return the stacked feature."""
        return self._feature

    def _estimates(self, n1: np.ndarray, cTo_true: np.ndarray | None) -> np.ndarray:
        if self.depth_source == 'ground_truth':
            if cTo_true is None:
                raise FeatureError('ground-truth lines requested but no camera pose is known')
            return self.target.line_points(cTo_true)
        if self.depth_source == 'desired':
            if self._P_star is None:
                raise FeatureError('desired lines are unknown before set_desired()')
            return self.depth_scale * self._P_star
        return np.stack([constant_depth_line(n, self.depth_constant) for n in n1])

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` with the true desired lines."""
        P = self.target.line_points(cTo_star)
        self._P_star = P
        s = self._feature.from_geometry(P)
        return s, self._feature.interaction_matrix(s, P)

    def from_truth(self, cTo):
        """``s`` from the true lines."""
        return self._feature.from_geometry(self.target.line_points(cTo))

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry, with the configured estimates."""
        P = self.target.line_points(cTo)
        n1 = np.stack([flines.line_planes(Pi)[0] for Pi in P])
        s = self._feature.from_normals(n1)
        return s, self._feature.interaction_matrix(s, self._estimates(n1, cTo))

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from two image points per line, lifted through the camera model."""
        self.check_camera(camera)
        n = self.target.n_lines
        uv, valid = measured_lines(meas, n)
        if not valid.all():
            lost = ', '.join(str(i) for i in np.flatnonzero(~valid))
            raise FeatureError(f'line(s) {lost} lost')
        ps = camera.lift(uv.reshape(-1, 2)).reshape(n, 2, 3)
        if not np.isfinite(ps).all():
            raise FeatureError('a line point cannot be lifted by the camera model')
        n1 = np.stack([flines.normal_from_sphere(p) for p in ps])
        s = self._feature.from_normals(n1)
        return s, self._feature.interaction_matrix(s, self._estimates(n1, cTo_true))
