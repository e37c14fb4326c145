"""Pinhole perspective camera: ξ = 0, φ = 1 of the unified model (thesis 1.4)."""

from __future__ import annotations

import math

import numpy as np

from .base import CameraModel, check_points, Intrinsics
from ..geometry.vectors import row_norms

#: points closer than this to the image plane (z, metres) are not imaged
MIN_DEPTH = 1e-6


class PerspectiveCamera(CameraModel):
    """``x = X/Z``, ``y = Y/Z`` (thesis 1.4); lift ``(x, y, 1)/‖·‖`` (thesis A.1, ξ = 0)."""

    name = 'perspective'
    xi = 0.0
    max_angle = np.pi / 2

    def __init__(self, intrinsics: Intrinsics):
        """Build from pixel intrinsics (thesis 1.9 with ``fu = f·l_u``)."""
        super().__init__(intrinsics)

    @classmethod
    def from_focal(cls, f: float, width: int = 640, height: int = 480,
                   u0: float | None = None, v0: float | None = None) -> 'PerspectiveCamera':
        """Square pixels, principal point at the image centre unless given."""
        u0 = (width - 1) / 2.0 if u0 is None else u0
        v0 = (height - 1) / 2.0 if v0 is None else v0
        return cls(Intrinsics(f, f, u0, v0, width, height))

    def project_metric(self, P: np.ndarray) -> np.ndarray:
        """
        ``(X/Z, Y/Z)`` (thesis 1.4); raises ``ValueError`` where ``Z = 0``.

        Points behind the camera get the algebraic value; :meth:`sees` rejects them.
        """
        P = check_points(P, 3)
        z = P[..., 2]
        if np.any(z == 0.0):
            raise ValueError('perspective projection undefined for Z = 0')
        return P[..., :2] / z[..., None]

    def lift_metric(self, m: np.ndarray) -> np.ndarray:
        """``(x, y, 1)/√(1 + x² + y²)`` (thesis A.1 with ξ = 0)."""
        m = check_points(m, 2, 'image points')
        p = np.empty(m.shape[:-1] + (3,))
        p[..., :2] = m
        p[..., 2] = 1.0
        p /= row_norms(p)[..., None]        # np.linalg.norm's sum, fewer calls
        return p

    def lift_pixels_py(self, uv: list) -> list:
        """:meth:`lift` in plain Python: ``(x, y, 1)/√(x² + y² + 1)`` per point (thesis A.1)."""
        m = self.pixels_to_metric_py(uv)
        sqrt = math.sqrt
        out = []
        for i in range(0, len(m), 2):
            x, y = m[i], m[i + 1]
            r = sqrt(x * x + y * y + 1.0)
            out.append((x / r, y / r, 1.0 / r))
        return out

    def project_metric_jacobian(self, P: np.ndarray) -> np.ndarray:
        """``∂(x, y)/∂P`` of thesis 1.4, shape ``(N, 2, 3)``."""
        P = check_points(P, 3)
        x, y, z = P[..., 0], P[..., 1], P[..., 2]
        if np.any(z == 0.0):
            raise ValueError('perspective projection Jacobian undefined for Z = 0')
        J = np.zeros(P.shape[:-1] + (2, 3))
        J[..., 0, 0] = 1.0 / z
        J[..., 0, 2] = -x / z ** 2
        J[..., 1, 1] = 1.0 / z
        J[..., 1, 2] = -y / z ** 2
        return J

    def sees(self, P: np.ndarray) -> np.ndarray:
        """Points in front of the camera, ``Z > MIN_DEPTH``."""
        P = np.asarray(P, dtype=float)
        return np.isfinite(P).all(axis=-1) & (P[..., 2] > MIN_DEPTH)

    def sphere_area_weight(self, m: np.ndarray) -> np.ndarray:
        """``dA_sphere/dA_image = p_sz³`` (thesis 2.64, D.8)."""
        return self.lift_metric(m)[..., 2] ** 3
