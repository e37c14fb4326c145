"""
Stage 2: image measurements → control features ``s`` and their matrix ``L``.

What the ``spherical_features`` node wraps.  For now the family is the
perspective point ``s1 = (x, y)`` (thesis eq. 2.1); the depth in ``L`` comes
from the simulator's ground truth, a constant, or the desired pose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .measurement import Measurement
from ..cameras.base import CameraModel
from ..features.base import Feature, FeatureError
from ..features.points import PointsXY
from ..geometry.se3 import inv

DEPTH_SOURCES = ('ground_truth', 'constant', 'desired')


@dataclass(frozen=True)
class FeatureSample:
    """Control features at one instant: labels, ``s`` (k,), ``L`` (k, 6)."""

    labels: tuple[str, ...]
    s: np.ndarray
    L: np.ndarray


def make_family(name: str, n_points: int) -> Feature:
    """Return the feature family object for a configured name."""
    if name == 'point_xy':
        return PointsXY(n_points)
    raise ValueError(f'unknown feature family {name!r}')


class ControlFeatureStage:
    """Computes ``s`` and ``L`` from measurements, and ``s*``, ``L*`` from a desired pose."""

    def __init__(self, family: str, target_points_o: np.ndarray,
                 depth_source: str = 'ground_truth', depth_constant: float = 3.0):
        self.target_points_o = np.asarray(target_points_o, dtype=float).reshape(-1, 3)
        self.n_points = self.target_points_o.shape[0]
        self.family = make_family(family, self.n_points)
        self.configure(depth_source, depth_constant)
        self._desired_depth: np.ndarray | None = None

    def configure(self, depth_source: str, depth_constant: float) -> None:
        """Change the depth estimate used in the current ``L``."""
        if depth_source not in DEPTH_SOURCES:
            raise ValueError(f'depth source must be one of {DEPTH_SOURCES}, got {depth_source!r}')
        if not (np.isfinite(depth_constant) and depth_constant > 0):
            raise ValueError(f'constant depth must be > 0, got {depth_constant}')
        self.depth_source = depth_source
        self.depth_constant = float(depth_constant)

    def _points_camera(self, cTo: np.ndarray) -> np.ndarray:
        return self.target_points_o @ cTo[:3, :3].T + cTo[:3, 3]

    def desired(self, cTo_desired: np.ndarray) -> FeatureSample:
        """``s*`` and ``L*`` at the desired pose (from the target model)."""
        P = self._points_camera(cTo_desired)
        s = self.family.from_geometry(P)
        self._desired_depth = P[:, 2].copy()
        return FeatureSample(self.family.labels(), s, self.family.interaction_matrix(s, P[:, 2]))

    def depths(self, oTc_true: np.ndarray | None) -> np.ndarray:
        """Depth estimate per point for the current ``L``."""
        if self.depth_source == 'constant':
            return np.full(self.n_points, self.depth_constant)
        if self.depth_source == 'desired':
            if self._desired_depth is None:
                raise FeatureError('desired depths are unknown until desired() was called')
            return self._desired_depth
        if oTc_true is None:
            raise FeatureError('ground-truth depth requested but no camera pose is known')
        Z = self._points_camera(inv(oTc_true))[:, 2]
        if np.any(Z <= 0):
            raise FeatureError('a target point is behind the camera')
        return Z

    def compute(self, meas: Measurement, camera: CameraModel,
                oTc_true: np.ndarray | None = None) -> FeatureSample:
        """``s`` and ``L`` from tracked dots; raises FeatureError when a dot is lost."""
        uv, valid = meas.points(self.n_points)
        if not valid.all():
            lost = ', '.join(str(i) for i in np.flatnonzero(~valid))
            raise FeatureError(f'point(s) {lost} lost')
        s = self.family.from_image(camera.pixel_to_metric(uv))
        L = self.family.interaction_matrix(s, self.depths(oTc_true))
        return FeatureSample(self.family.labels(), s, L)
