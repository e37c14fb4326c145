"""
Point feature families (thesis §2.1, J⊕ paper): measured dots lifted to the sphere.

``point_xy`` (perspective ``(x, y)``, thesis 2.1), ``point_cylindrical``
(``(ρ, θ)``), ``point_sphere`` / ``point_spherical`` /
``point_spherical_cartesian`` (points on the unit sphere, thesis §2.1),
``point_catadioptric`` (the unified model's image point), ``point_cloud``
(decoupled cloud features, thesis §3.3), and the point-pair families
``point_pair_segment``, ``point_pair_normalised`` and
``point_pair_distance_orientation`` (thesis 2.19–2.22).  The 3D estimates of
``L`` (depth ``Z``, distance ``‖P‖`` or the points) come from the
``depth.source`` of :mod:`vs_ros.core.kinds.base.family`.
"""

from __future__ import annotations

import math

import numpy as np

from ..base.family import ControlFamily
from ...features import point_pairs as pp, points as fpoints
from ...features.base import Feature, FeatureError
from ...features.point_cloud import PointCloudDecoupled
from ...features.point_pairs import (PointPairDistance, PointPairOrientation, PointPairSegment,
                                     PointPairSegmentNormalised)
from ...geometry.vectors import row_norms

_isfinite, _sqrt, _INF = math.isfinite, math.sqrt, math.inf
_PY_POINTS = fpoints._PY_POINTS
#: image-plane families with a plain-Python path from the metric points
_PY_IMAGE_PLANE = ('point_xy', 'point_pair_segment', 'point_pair_normalised')
#: families on the sphere whose estimates are the points cP̂, with a plain-Python path
_PY_SPHERE_POINTS = ('point_cloud', 'point_pair_distance_orientation')

POINT_FAMILIES = ('point_xy', 'point_cylindrical', 'point_sphere', 'point_spherical',
                  'point_spherical_cartesian', 'point_catadioptric', 'point_cloud',
                  'point_pair_segment', 'point_pair_normalised', 'point_pair_distance_orientation')
#: image-plane families whose value comes from the perspective (x, y) of the points
_FROM_XY = ('point_cylindrical', 'point_pair_segment', 'point_pair_normalised')
#: per-point families whose measured (s, L) come from one pass over the lifted points
_ONE_PASS = ('point_cylindrical', 'point_sphere', 'point_spherical', 'point_spherical_cartesian',
             'point_catadioptric')


class PointControlFamily(ControlFamily):
    """Point families: measured dots lifted to the sphere; depths, distances or points."""

    kind = 'points'
    names = POINT_FAMILIES
    image_points = ('point_xy',)
    perspective_only = ('point_xy', 'point_cylindrical', 'point_pair_segment',
                        'point_pair_normalised')

    _CLASSES = {
        'point_xy': fpoints.PointsXY, 'point_cylindrical': fpoints.PointsCylindrical,
        'point_sphere': fpoints.PointsSphere, 'point_spherical': fpoints.PointsSpherical,
        'point_spherical_cartesian': fpoints.PointsSphericalCartesian,
    }

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, xi: float = 0.0,
                 cloud_pairs=((0, 1), (0, 2)), cloud_frame=(0, 1)):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        n = target.n_points
        if name == 'point_catadioptric':
            self._feature = fpoints.PointsCatadioptric(n, xi)
        elif name in ('point_pair_segment', 'point_pair_normalised'):
            self._feature = (PointPairSegment() if name == 'point_pair_segment'
                             else PointPairSegmentNormalised())
        elif name == 'point_pair_distance_orientation':
            self._feature = PairDistanceOrientation()
        elif name == 'point_cloud':
            self._feature = PointCloudDecoupled(n, distance_pairs=tuple(map(tuple, cloud_pairs)),
                                                frame_pair=tuple(cloud_frame))
        else:
            self._feature = self._CLASSES[name](n)
        # which estimate the matrix takes: depth Z, distance ‖P‖, or the points P
        self._estimate = ('Z' if name in ('point_xy',) + _FROM_XY
                          else 'P' if name in ('point_cloud', 'point_pair_distance_orientation')
                          else 'dist')
        self._P_star: np.ndarray | None = None

    @property
    def feature(self) -> Feature:
        """Return the feature-library object."""
        return self._feature

    def _value(self, P_or_ps: np.ndarray, on_sphere: bool) -> np.ndarray:
        f = self._feature
        if self.name == 'point_xy':
            p = P_or_ps
            if np.any(p[:, 2] <= 0):
                raise FeatureError('a point is behind the image plane')
            return (p[:, :2] / p[:, 2:3]).reshape(-1)
        if self.name in _FROM_XY:
            p = P_or_ps
            if np.any(p[:, 2] <= 0):
                raise FeatureError('a point is behind the image plane')
            return f.from_xy(p[:, :2] / p[:, 2:3])
        ps = P_or_ps if on_sphere else P_or_ps / row_norms(P_or_ps)[:, None]
        return f.from_sphere(ps)

    def _estimates(self, ps: np.ndarray, P_true: np.ndarray | None):
        kind = self._estimate
        if self.depth_source == 'ground_truth':
            if P_true is None:
                raise FeatureError('ground-truth depth requested but no camera pose is known')
            P = P_true
        elif self.depth_source == 'desired':
            if self._P_star is None:
                raise FeatureError('desired depths are unknown before set_desired()')
            # thesis §3.2: |P̂zi| = k |P*zi| (k = depth.scale)
            k = self.depth_scale
            if kind == 'Z':
                return k * self._P_star[:, 2]
            P = fpoints.estimated_points(ps, k * row_norms(self._P_star))
        else:
            if kind == 'Z':
                return np.full(self.target.n_points, self.depth_constant)
            P = fpoints.estimated_points(ps, fpoints.distance_from_depth_guess(
                ps, self.depth_constant))
        if kind == 'Z':
            if np.any(P[:, 2] <= 0):
                raise FeatureError('a target point is behind the camera')
            return P[:, 2]
        return row_norms(P) if kind == 'dist' else P

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` (true desired depths)."""
        P = self.target.camera_points(cTo_star)
        self._P_star = P
        self._P_star_z, self._P_star_norms = P[:, 2].tolist(), row_norms(P).tolist()
        if self.name in ('point_cloud', 'point_pair_distance_orientation'):
            s = self._feature.set_desired(P)
        else:
            s = self._value(P, on_sphere=False)
        est = P[:, 2] if self._estimate == 'Z' else (
            row_norms(P) if self._estimate == 'dist' else P)
        return s, self._feature.interaction_matrix(s, est)

    def from_truth(self, cTo):
        """``s`` from the true points."""
        return self._value(self.target.camera_points(cTo), on_sphere=False)

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry."""
        P = self.target.camera_points(cTo)
        s = self._value(P, on_sphere=False)
        ps = P / row_norms(P)[:, None]
        return s, self._feature.interaction_matrix(s, self._estimates(ps, P))

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from tracked dots (pixels → sphere via the camera model)."""
        self.check_camera(camera)
        if self.name == 'point_catadioptric':
            xi = camera.xi or 0.0
            if abs(xi - self._feature.xi) > 1e-12:
                self._feature = fpoints.PointsCatadioptric(self.target.n_points, xi)
        fast = self._compute_py(meas, camera, cTo_true)
        if fast is not None:
            return fast
        uv, valid = meas.points(self.target.n_points)
        if not valid.all():
            lost = ', '.join(str(i) for i in np.flatnonzero(~valid))
            raise FeatureError(f'point(s) {lost} lost')
        if self.name == 'point_xy':
            # the fast path of the node: s = (x, y) straight from the pixels (no lift to the
            # sphere and back; check_camera made it a perspective camera) and depths only
            s = camera.pixel_to_metric(uv).reshape(-1)
            P_true = None if cTo_true is None else self.target.camera_points(cTo_true)
            return s, self._feature.interaction_matrix(s, self._estimates(None, P_true))
        ps = camera.lift(uv)
        P_true = None if cTo_true is None else self.target.camera_points(cTo_true)
        if self.name in _ONE_PASS:
            # the nodes' fast path for the per-point families: s and L in one pass over
            # the lifted points (_SphericalPoints.value_and_matrix)
            if self.name in _FROM_XY and np.any(ps[:, 2] <= 0):
                raise FeatureError('a point is behind the image plane')
            return self._feature.value_and_matrix(ps, self._estimates(ps, P_true))
        s = self._value(ps, on_sphere=True)
        return s, self._feature.interaction_matrix(s, self._estimates(ps, P_true))

    def _compute_py(self, meas, camera, cTo_true):
        """
        :meth:`compute` in plain Python for a few points (the nodes' every frame), or None.

        For every point family (``point_xy`` and the segments from the metric points,
        the one-pass families of :data:`_ONE_PASS` from the lifted points, ``point_cloud``
        and ``point_pair_distance_orientation`` from the lifted and the estimated points)
        with up to ``_PY_POINTS`` points and a camera with a scalar lift
        (:meth:`~vs_ros.core.cameras.base.CameraModel.lift_pixels_py`): the gather
        of the dots, the lift, the true points and the estimates, then the same
        formulas as the numpy path (``PointsXY.rows_py``, the features' ``value_rows_py``
        and ``_value_rows_py``), packed by one numpy call each for ``s`` and ``L`` —
        no intermediate arrays.  Anything the numpy path would reject (a lost dot,
        a point behind the camera, an estimate that is not finite and > 0, a
        singular chart) returns None, and the numpy path raises its error.
        """
        name, n = self.name, self.target.n_points
        if n > _PY_POINTS or not (name in _PY_IMAGE_PLANE or name in _ONE_PASS
                                  or name in _PY_SPHERE_POINTS):
            return None
        uv = meas.points_py(n)
        if uv is None:
            return None
        if name in _PY_IMAGE_PLANE:
            ps = None
            m = camera.pixels_to_metric_py(uv)       # check_camera: a perspective camera
        else:
            ps = camera.lift_pixels_py(uv)
            if ps is None or (name in _FROM_XY and min(p[2] for p in ps) <= 0.0):
                return None
        est = self._estimates_py(ps, cTo_true, n)
        if est is None:
            return None
        f = self._feature
        if name == 'point_xy':
            out = m, fpoints.PointsXY.rows_py(m, [1.0 / z for z in est])
        elif name in _PY_IMAGE_PLANE:               # the segment families (two points)
            out = f.value_rows_py(m, est)
        elif name in _PY_SPHERE_POINTS:             # estimates: the points cP̂
            out = f.value_rows_py(ps, est)
        else:
            out = f._value_rows_py(ps, est)
        if out is None:
            return None
        s, rows = out
        if not (_isfinite(sum(rows)) and _isfinite(sum(s))):
            return None
        return np.array(s), np.array(rows).reshape(-1, 6)

    def _estimates_py(self, ps, cTo_true, n):
        """:meth:`_estimates` (depths ``Z`` or distances) as a list, or None (numpy decides)."""
        src, kind = self.depth_source, self._estimate
        if src == 'ground_truth':
            if cTo_true is None:
                return None
            (r0, r1, r2, t0), (r3, r4, r5, t1), (r6, r7, r8, t2) = cTo_true.tolist()[:3]
            P_o = self._points_o_py
            if kind == 'Z':
                est = [r6 * x + r7 * y + r8 * z + t2 for x, y, z in P_o]
            else:
                P = [(r0 * x + r1 * y + r2 * z + t0, r3 * x + r4 * y + r5 * z + t1,
                      r6 * x + r7 * y + r8 * z + t2) for x, y, z in P_o]
                if kind == 'P':
                    return P                  # the estimated points: the true ones
                est = [_sqrt(px * px + py * py + pz * pz) for px, py, pz in P]
        elif src == 'desired':
            if self._P_star is None:
                return None
            k = self.depth_scale
            est = [k * d for d in (self._P_star_z if kind == 'Z' else self._P_star_norms)]
        else:
            c = self.depth_constant
            if kind == 'Z':
                est = [c] * n
            else:                      # thesis §3.1.2: |P̂z| / |p_sz| along the measured ray
                c = abs(c)
                if min(abs(p[2]) for p in ps) < fpoints.SINGULAR_TOLERANCE:
                    return None
                est = [c / abs(p[2]) for p in ps]
        if not all(0.0 < e < _INF for e in est):
            return None
        if kind == 'P':                # cP̂ = ‖cP̂‖ p_s along the measured rays
            return [(p[0] * d, p[1] * d, p[2] * d) for p, d in zip(ps, est)]
        return est

    @property
    def _points_o_py(self) -> list:
        pts = self.__dict__.get('_points_o_list')
        if pts is None:
            # the points camera_points() moves (a marked sphere's marks, for one)
            pts = self._points_o_list = self.target.camera_points(np.eye(4)).tolist()
        return pts


class PairDistanceOrientation(Feature):
    """
    Two points as ``(d12, ζ)``: distance on the sphere (thesis 2.19) and orientation (2.20–2.22).

    Four components: d12 controls translation only (rotation invariant), ζ is
    tied to the rotation by −I3; together they fix 4 of the 6 DOF.
    """

    name = 'point_pair_distance_orientation'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def __init__(self):
        self._d = PointPairDistance()
        self._zeta = PointPairOrientation()

    def labels(self) -> tuple[str, ...]:
        """Return ``d12`` then the ζ components."""
        return self._d.labels() + self._zeta.labels()

    def set_desired(self, P_star: np.ndarray) -> np.ndarray:
        """Fix V* from the desired points; return s*."""
        self._zeta.set_desired(P_star)
        return self.from_geometry(P_star)

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """Return ``s`` from the two unit vectors (2, 3)."""
        return np.concatenate([self._d.from_sphere(ps), self._zeta.from_sphere(ps)])

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """Return ``s`` from the two points in the camera frame."""
        return self.from_sphere(P / row_norms(P)[:, None])

    def interaction_matrix(self, s: np.ndarray, P_hat: np.ndarray) -> np.ndarray:
        """Stack (2.19) and the exact ζ matrix ``L_ω⁻(ζ)[L_ωv, −I3]``."""
        s = np.asarray(s, dtype=float)
        return np.vstack([self._d.interaction_matrix(s[:1], P_hat),
                          self._zeta.interaction_matrix(s[1:], P_hat)])

    def value_rows_py(self, ps, P_hat) -> tuple[list, list] | None:
        """
        ``s`` and the rows of ``L`` as flat lists, in plain Python (the nodes' every frame).

        ``ps``: the two measured unit vectors (3-tuples); ``P_hat``: the two estimated
        points.  :meth:`from_sphere` then :meth:`interaction_matrix`; None where they
        would raise (no ``V*``, a singular frame, coincident points, a bad estimate).
        """
        V_star = self._zeta.V_star
        h = [pp.unit_py(p) for p in ps] + [pp.unit_py(P) for P in P_hat]
        if V_star is None or None in h:
            return None
        (p1, _), (p2, _), (e1, i1), (e2, i2) = h
        zeta = pp.zeta_py(p1, p2, V_star.tolist())
        drow = pp.distance_row_py(e1, e2, i1, i2)
        L_wv = pp.orientation_translation_py(e1, e2, i1, i2)
        if zeta is None or drow is None or L_wv is None:
            return None
        s = [pp.distance_py(p1, p2), *zeta]
        return s, drow + [0.0, 0.0, 0.0] + pp.zeta_rows_py(zeta, L_wv)
