"""
Pose-based control families of tag targets: PBVS and 2.5D from the tags' corners.

The pose ``cTo`` comes from the measured corners by ``cv2.solvePnP``:
``SOLVEPNP_IPPE_SQUARE`` for one tag (the four corners in OpenCV's canonical
order), ``SOLVEPNP_IPPE`` for a board's coplanar corners.  The corners are first
lifted to the sphere through the camera model of the CameraInfo and put on
the plane ``z = 1`` (``x = p_x/p_z``), so PnP runs with ``K = I`` and no
distortion, and the same code serves the perspective, catadioptric and
fish-eye models (every corner must be in front of the camera, ``p_z > 0``).

* ``pbvs``: ``s = (ᶜ*t_c, θu(ᶜ*R_c))``, ``s* = 0`` (ViSP ``vpFeatureTranslation``
  cdMc + ``vpFeatureThetaU`` cdRc, :mod:`vs_ros.core.features.pose`): the
  camera centre moves on a straight line.
* ``pbvs_cmo``: ``s = (ᶜt_o, θu(ᶜ*R_c))``, ``s* = (ᶜ*t_o, 0)``: the target's
  origin moves on a straight line in the image.
* ``hybrid_2d5``: ``s = (x, y, log(Z/Z*), θu(ᶜ*R_c))`` of the target's origin
  (Malis' 2.5D), ``s* = (x*, y*, 0, 0)``.

``L`` needs no depth estimate (the pose gives it), so these families never
read the simulator's pose.
"""

from __future__ import annotations

import cv2
import numpy as np

from ..base.family import ControlFamily
from ...features.base import Feature, FeatureError
from ...features.pose import Hybrid2D5, PoseThetaU, PoseTranslation
from ...geometry.se3 import inv, make_pose
from ...vision.measurement import Measurement

__all__ = ['TAG_POSE_FAMILIES', 'TagPoseFamily', 'pose_from_corners']

TAG_POSE_FAMILIES = ('pbvs', 'pbvs_cmo', 'hybrid_2d5')
_LABELS = {'pbvs': ('tx', 'ty', 'tz', 'tux', 'tuy', 'tuz'),
           'pbvs_cmo': ('tx', 'ty', 'tz', 'tux', 'tuy', 'tuz'),
           'hybrid_2d5': ('x', 'y', 'logZ', 'tux', 'tuy', 'tuz')}


def _canonical_order(points_o: np.ndarray):
    """Return the indices of one tag's corners in IPPE_SQUARE's order, or None (not one)."""
    if len(points_o) != 4 or np.abs(points_o[:, 2]).max() > 1e-12:
        return None
    h = 0.5 * (points_o[:, 0].max() - points_o[:, 0].min())
    canon = np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
    order = []
    for c in canon:
        d = np.linalg.norm(points_o[:, :2] - c, axis=1)
        i = int(np.argmin(d))
        if d[i] > 1e-9 * max(h, 1.0):
            return None
        order.append(i)
    return order if len(set(order)) == 4 else None


def pose_from_corners(points_o: np.ndarray, rays: np.ndarray, scale: float = 1000.0) -> np.ndarray:
    """
    Return ``cTo`` from object points (N, 3) in ``z = 0`` and their unit rays (N, 3).

    One tag: ``SOLVEPNP_IPPE_SQUARE``; more coplanar points: ``SOLVEPNP_IPPE``;
    then ``solvePnPRefineLM`` (IPPE alone was measured 2.4 mrad off for corners
    0.012 px off near the fronto-parallel pose; the refinement brings it to the
    reprojection optimum).  The plane ``z = 1`` is scaled by ``scale`` (a
    pixel-like unit, ``K = diag(scale, scale, 1)``) for OpenCV's tolerances.
    Raises FeatureError when a ray is not in front of the camera or PnP fails.
    """
    rays = np.asarray(rays, dtype=float)
    if np.any(rays[:, 2] <= 1e-6):
        raise FeatureError('a corner is not in front of the camera: no pose from PnP')
    m = np.ascontiguousarray(scale * rays[:, :2] / rays[:, 2:3])
    K = np.diag([scale, scale, 1.0])
    P = np.ascontiguousarray(points_o, dtype=float)
    order = _canonical_order(P)
    ok, rvec, tvec = False, None, None
    if order is not None:
        P, m = P[order], m[order]
        ok, rvec, tvec = cv2.solvePnP(P, m, K, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)
    # IPPE fails on an exactly fronto-parallel view (measured): then SQPnP, then iterative
    for flag in (cv2.SOLVEPNP_IPPE, cv2.SOLVEPNP_SQPNP, cv2.SOLVEPNP_ITERATIVE):
        if ok and np.isfinite(rvec).all() and np.isfinite(tvec).all():
            break
        try:
            ok, rvec, tvec = cv2.solvePnP(P, m, K, None, flags=flag)
        except cv2.error:
            ok = False
    if not ok or not (np.isfinite(rvec).all() and np.isfinite(tvec).all()):
        raise FeatureError('PnP found no pose for the corners')
    rvec, tvec = cv2.solvePnPRefineLM(P, m, K, None, rvec, tvec,
                                      (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 50,
                                       1e-12))
    R, _ = cv2.Rodrigues(rvec)
    return make_pose(R, tvec.reshape(3))


class _PoseFeature(Feature):
    """The six stacked components as one feature (labels; no angle is wrapped, as ViSP)."""

    name = 'pose'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def __init__(self, labels):
        self._labels = tuple(labels)

    def labels(self):
        """Return the six labels."""
        return self._labels

    def from_geometry(self, geometry):
        """Not used: the family computes ``s`` (see :class:`TagPoseFamily`)."""
        raise FeatureError('a tag pose feature is computed by its family')

    def interaction_matrix(self, s, estimates=None):
        """Not used: the family computes ``L``."""
        raise FeatureError('a tag pose feature is computed by its family')


class TagPoseFamily(ControlFamily):
    """PBVS and 2.5D features from the pose of the tags (module docstring)."""

    kind = 'tags'
    names = TAG_POSE_FAMILIES

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        self.n = target.n_points
        self._t = PoseTranslation('cMo' if name == 'pbvs_cmo' else 'cdMc')
        self._r = PoseThetaU('cdRc')
        self._hybrid = None
        self._cdTo = None
        self._feature = _PoseFeature(_LABELS[name])

    @property
    def feature(self):
        """Return the stacked six components as one feature: labels and angular mask."""
        return self._feature

    def uses_pose(self) -> bool:
        """Return False: the pose comes from the corners, not from the simulator."""
        return False

    def _sL(self, cTo: np.ndarray):
        if self._cdTo is None:
            raise FeatureError('the desired pose is unknown before set_desired()')
        cdTc = self._cdTo @ inv(cTo)
        if self.name == 'hybrid_2d5':
            s = self._hybrid.from_geometry((cTo[:3, 3], cdTc))
            return s, self._hybrid.interaction_matrix(s)
        st = self._t.from_geometry(cTo if self.name == 'pbvs_cmo' else cdTc)
        sr = self._r.from_geometry(cdTc)
        return (np.concatenate([st, sr]),
                np.vstack([self._t.interaction_matrix(st, cdTc), self._r.interaction_matrix(sr)]))

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)``."""
        self._cdTo = np.asarray(cTo_star, dtype=float).copy()
        if self.name == 'hybrid_2d5':
            z = float(self._cdTo[2, 3])
            if z <= 0:
                raise FeatureError('hybrid_2d5: the target origin is behind the desired camera')
            self._hybrid = Hybrid2D5(z)
        return self._sL(self._cdTo)

    def from_truth(self, cTo):
        """``s`` from the true pose."""
        return self._sL(cTo)[0]

    def compute_truth(self, cTo):
        """``(s, L)`` from the true pose (no image)."""
        return self._sL(cTo)

    def compute(self, meas: Measurement, camera, cTo_true):
        """``(s, L)`` from the measured corners' pose (PnP through the camera model)."""
        uv, valid = meas.points(self.n)
        if not valid.any():
            raise FeatureError('every tag corner is lost')
        if not valid.all() and self.target.type == 'tag':
            raise FeatureError('the tag is lost')
        if valid.sum() < 4:
            raise FeatureError('fewer than 4 corners: no pose')
        idx = np.flatnonzero(valid)
        cTo = pose_from_corners(self.target.points_o[idx], camera.lift(uv[idx]))
        return self._sL(cTo)
