"""
Control families of tag targets: the point features (thesis §2.1) of the tags' corners.

``tag_point_xy`` (perspective ``(x, y)``, thesis 2.1), ``tag_point_sphere``
(``p_s``), ``tag_point_spherical`` (``(φ, θ)``, thesis 2.15) and
``tag_point_spherical_cartesian`` — the point families of
:mod:`vs_ros.core.features.points` on the target's corners (4 per tag, tag
after tag, each tag's TL, TR, BR, BL).  These features are separable: the
rows of point ``i`` depend on point ``i`` only, so when some tags of a
``tag_board`` are hidden, ``s`` and ``L`` are computed on the visible
corners and labelled with their own indices (``x5, y5, …``): the controller
(``partial_features``) selects the matching rows of ``s*`` and ``L*`` and
commands zero velocity when those rows no longer have the task's rank.  A
single ``tag`` needs its four corners (it is decoded whole or not at all).

The 3D estimates of ``L`` follow ``depth.source`` as for dots
(:mod:`vs_ros.core.kinds.base.family`): true depths / distances, the desired ones
(× ``depth.scale``), or the constant guess ``depth.constant``.
"""

from __future__ import annotations

import numpy as np

from ..base.family import ControlFamily
from ...features import points as fpoints
from ...features.base import Feature, FeatureError

__all__ = ['TAG_FAMILIES', 'TagPointFamily', 'MIN_POINTS']

#: the families, and the point feature class each applies to the corners
_CLASSES = {'tag_point_xy': fpoints.PointsXY, 'tag_point_sphere': fpoints.PointsSphere,
            'tag_point_spherical': fpoints.PointsSpherical,
            'tag_point_spherical_cartesian': fpoints.PointsSphericalCartesian}
TAG_FAMILIES = tuple(_CLASSES)
#: fewest visible corners a partial (board) measurement may have: one whole tag
MIN_POINTS = 4


class TagPointFamily(ControlFamily):
    """Point features of the tags' corners; partial sets for boards (module docstring)."""

    kind = 'tags'
    names = TAG_FAMILIES
    image_points = ('tag_point_xy',)
    perspective_only = ('tag_point_xy',)

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        self._cls = _CLASSES[name]
        self.n = target.n_points
        self._feature = self._cls(self.n)
        self._per = len(self._feature.labels()) // self.n
        self._estimate = 'Z' if name == 'tag_point_xy' else 'dist'
        self._P_star: np.ndarray | None = None
        #: a board may lose tags (the visible corners still give features); a lone tag not
        self.partial = target.type == 'tag_board'

    @property
    def feature(self) -> Feature:
        """Return the feature-library object of all the corners."""
        return self._feature

    def _value(self, f: Feature, ps: np.ndarray) -> np.ndarray:
        """``s`` of unit vectors ``ps`` (k, 3) for feature ``f``."""
        if self.name == 'tag_point_xy':
            if np.any(ps[:, 2] <= 0):
                raise FeatureError('a corner is behind the image plane')
            return (ps[:, :2] / ps[:, 2:3]).reshape(-1)
        return f.from_sphere(ps)

    def _estimates(self, idx: np.ndarray, ps: np.ndarray, P_true: np.ndarray | None):
        """Depths (``Z``) or distances of corners ``idx`` (unit rays ``ps``) for ``L``."""
        if self.depth_source == 'ground_truth':
            if P_true is None:
                raise FeatureError('ground-truth depth requested but no camera pose is known')
            P = P_true[idx]
            if np.any(P[:, 2] <= 0):
                raise FeatureError('a target corner is behind the camera')
            return P[:, 2] if self._estimate == 'Z' else np.linalg.norm(P, axis=1)
        if self.depth_source == 'desired':
            if self._P_star is None:
                raise FeatureError('desired depths are unknown before set_desired()')
            Ps = self._P_star[idx]
            k = self.depth_scale
            return k * (Ps[:, 2] if self._estimate == 'Z' else np.linalg.norm(Ps, axis=1))
        if self._estimate == 'Z':
            return np.full(len(idx), self.depth_constant)
        return fpoints.distance_from_depth_guess(ps, self.depth_constant)

    def _rows(self, idx: np.ndarray, ps: np.ndarray, P_true):
        """``(labels, s, L)`` of the corners ``idx`` (all of them: the full feature)."""
        f = self._feature if len(idx) == self.n else self._cls(len(idx))
        s = self._value(f, ps)
        L = f.interaction_matrix(s, self._estimates(idx, ps, P_true))
        full = self._feature.labels()
        labels = tuple(full[i * self._per + c] for i in idx for c in range(self._per))
        return labels, s, L

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` of every corner (true desired depths)."""
        P = self.target.camera_points(cTo_star)
        self._P_star = P
        ps = P / np.linalg.norm(P, axis=1, keepdims=True)
        s = self._value(self._feature, ps)
        est = P[:, 2] if self._estimate == 'Z' else np.linalg.norm(P, axis=1)
        return s, self._feature.interaction_matrix(s, est)

    def from_truth(self, cTo):
        """``s`` of every corner from the true geometry."""
        P = self.target.camera_points(cTo)
        return self._value(self._feature, P / np.linalg.norm(P, axis=1, keepdims=True))

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry (every corner)."""
        P = self.target.camera_points(cTo)
        ps = P / np.linalg.norm(P, axis=1, keepdims=True)
        _, s, L = self._rows(np.arange(self.n), ps, P)
        return s, L

    def compute_labelled(self, meas, camera, cTo_true):
        """``(labels, s, L)`` from the measured corners: all, or a board's visible tags."""
        self.check_camera(camera)
        uv, valid = meas.points(self.n)
        if not valid.all():
            lost = sorted({int(i) // 4 for i in np.flatnonzero(~valid)})
            ids = [self.target.scene_object.tags[k].id for k in lost]
            if not self.partial:
                raise FeatureError(f'tag {ids[0]} lost')
            if valid.sum() < MIN_POINTS:
                raise FeatureError(f'every tag of the board is lost (ids {ids})')
        idx = np.flatnonzero(valid)
        ps = camera.lift(uv[idx])
        P_true = None if cTo_true is None else self.target.camera_points(cTo_true)
        return self._rows(idx, ps, P_true)

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` of every corner; FeatureError when any is lost (see compute_labelled)."""
        labels, s, L = self.compute_labelled(meas, camera, cTo_true)
        if len(s) != len(self._feature.labels()):
            raise FeatureError('some tags of the board are lost')
        return s, L
