"""Image-point features.

``PointsXY``: ``s1 = (x, y)`` per point, normalised perspective coordinates,
with the interaction matrix of thesis eq. 2.1 (paper eq. 4).
"""

from __future__ import annotations

import numpy as np

from .base import Feature, FeatureError


def _as_points(P: np.ndarray, n: int | None) -> np.ndarray:
    P = np.asarray(P, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3:
        raise FeatureError(f'expected (N, 3) points, got shape {P.shape}')
    if n is not None and P.shape[0] != n:
        raise FeatureError(f'expected {n} points, got {P.shape[0]}')
    if not np.isfinite(P).all():
        raise FeatureError('points contain NaN or inf')
    return P


class PointsXY(Feature):
    """``s = (x1, y1, …, xN, yN)``, ``x = X/Z``, ``y = Y/Z`` (thesis 2.1)."""

    name = 'point_xy'
    cameras = frozenset({'perspective'})

    def __init__(self, n_points: int):
        if int(n_points) < 1:
            raise ValueError(f'n_points must be >= 1, got {n_points}')
        self.n_points = int(n_points)

    def labels(self) -> tuple[str, ...]:
        return tuple(f'{c}{i}' for i in range(self.n_points) for c in ('x', 'y'))

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """``s`` from points ``cP`` (N, 3) in the camera frame; needs ``Z > 0``."""
        P = _as_points(P, self.n_points)
        if np.any(P[:, 2] <= 0):
            raise FeatureError('a point is behind the camera (Z <= 0)')
        return (P[:, :2] / P[:, 2:3]).reshape(-1)

    def from_image(self, m: np.ndarray) -> np.ndarray:
        """``s`` from measured metric image points (N, 2) (perspective camera)."""
        m = np.asarray(m, dtype=float)
        if m.shape != (self.n_points, 2):
            raise FeatureError(f'expected ({self.n_points}, 2) image points, got {m.shape}')
        if not np.isfinite(m).all():
            raise FeatureError('image points contain NaN or inf')
        return m.reshape(-1).copy()

    def interaction_matrix(self, s: np.ndarray, Z) -> np.ndarray:
        """Thesis eq. 2.1 stacked over the points; ``Z`` a scalar or (N,) depths."""
        s = np.asarray(s, dtype=float)
        if s.shape != (2 * self.n_points,):
            raise FeatureError(f'expected s of shape ({2 * self.n_points},), got {s.shape}')
        Z = np.broadcast_to(np.asarray(Z, dtype=float), (self.n_points,))
        if not np.all(np.isfinite(Z)) or np.any(Z <= 0):
            raise FeatureError(f'depths must be finite and > 0, got {Z}')
        x, y = s[0::2], s[1::2]
        iz = 1.0 / Z
        L = np.empty((self.n_points, 2, 6))
        L[:, 0, 0] = -iz
        L[:, 0, 1] = 0.0
        L[:, 0, 2] = x * iz
        L[:, 0, 3] = x * y
        L[:, 0, 4] = -(1.0 + x * x)
        L[:, 0, 5] = y
        L[:, 1, 0] = 0.0
        L[:, 1, 1] = -iz
        L[:, 1, 2] = y * iz
        L[:, 1, 3] = 1.0 + y * y
        L[:, 1, 4] = -x * y
        L[:, 1, 5] = -x
        return L.reshape(2 * self.n_points, 6)
