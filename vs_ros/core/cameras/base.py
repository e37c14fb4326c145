"""Common interface of every central camera model (thesis §1.1, digest §1).

A model maps a 3D point ``cP`` in the camera (optical) frame to a *metric*
image point ``m = (x, y)`` and then to pixels with the intrinsics
``a = (fu, fv, u0, v0)`` (thesis 1.9).  Every model can *lift* an image point
back to the unit sphere (digest §1.6), which is what makes the features of
the thesis camera-agnostic.

All methods are vectorised: points are ``(N, 3)`` arrays, image points
``(N, 2)``.  A single point ``(3,)`` / ``(2,)`` is accepted and returned with
the same leading shape.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Intrinsics:
    """Pixel intrinsics ``(fu, fv, u0, v0)`` in pixels (thesis 1.9), plus image size."""

    fu: float
    fv: float
    u0: float
    v0: float
    width: int = 640
    height: int = 480

    def __post_init__(self):
        vals = (self.fu, self.fv, self.u0, self.v0)
        if not all(np.isfinite(v) for v in vals):
            raise ValueError(f'intrinsics must be finite, got {vals}')
        if self.fu <= 0 or self.fv <= 0:
            raise ValueError(f'focal lengths must be > 0, got fu={self.fu}, fv={self.fv}')
        if int(self.width) <= 0 or int(self.height) <= 0:
            raise ValueError(f'image size must be positive, got {self.width}x{self.height}')

    @property
    def K(self) -> np.ndarray:
        """3×3 camera matrix."""
        return np.array([[self.fu, 0.0, self.u0], [0.0, self.fv, self.v0], [0.0, 0.0, 1.0]])


class CameraModel(ABC):
    """A central camera: project, lift, Jacobian, validity (thesis §1.1)."""

    #: name used in configs and CameraInfo (``distortion_model`` where standard)
    name: str = 'abstract'

    def __init__(self, intrinsics: Intrinsics):
        self.intrinsics = intrinsics

    # --- pixels <-> metric image coordinates (thesis 1.9) -------------------
    def metric_to_pixel(self, m: np.ndarray) -> np.ndarray:
        """``u = fu x + u0``, ``v = fv y + v0`` (thesis 1.9)."""
        m = np.asarray(m, dtype=float)
        k = self.intrinsics
        return np.stack([k.fu * m[..., 0] + k.u0, k.fv * m[..., 1] + k.v0], axis=-1)

    def pixel_to_metric(self, uv: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`metric_to_pixel` (digest §1.5)."""
        uv = np.asarray(uv, dtype=float)
        k = self.intrinsics
        return np.stack([(uv[..., 0] - k.u0) / k.fu, (uv[..., 1] - k.v0) / k.fv], axis=-1)

    def moments_to_metric(self, gu, gv, n20, n11, n02):
        """Centred normalised image moments from pixels to metric units (thesis 3.8)."""
        k = self.intrinsics
        return ((gu - k.u0) / k.fu, (gv - k.v0) / k.fv,
                n20 / k.fu ** 2, n11 / (k.fu * k.fv), n02 / k.fv ** 2)

    def moments_to_pixel(self, gx, gy, n20, n11, n02):
        """Inverse of :meth:`moments_to_metric`."""
        k = self.intrinsics
        return (gx * k.fu + k.u0, gy * k.fv + k.v0,
                n20 * k.fu ** 2, n11 * k.fu * k.fv, n02 * k.fv ** 2)

    # --- the model itself ---------------------------------------------------
    @abstractmethod
    def project_metric(self, P: np.ndarray) -> np.ndarray:
        """3D points in the camera frame → metric image points ``(x, y)``."""

    @abstractmethod
    def lift_metric(self, m: np.ndarray) -> np.ndarray:
        """Metric image points → unit vectors on the sphere (digest §1.6)."""

    @abstractmethod
    def project_metric_jacobian(self, P: np.ndarray) -> np.ndarray:
        """``∂(x, y)/∂P``, shape ``(N, 2, 3)``."""

    @abstractmethod
    def sees(self, P: np.ndarray) -> np.ndarray:
        """Boolean mask of points the model can image (ignoring image bounds)."""

    def project(self, P: np.ndarray) -> np.ndarray:
        """3D points in the camera frame → pixels."""
        return self.metric_to_pixel(self.project_metric(P))

    def lift(self, uv: np.ndarray) -> np.ndarray:
        """Pixels → unit vectors on the sphere."""
        return self.lift_metric(self.pixel_to_metric(uv))

    def project_jacobian(self, P: np.ndarray) -> np.ndarray:
        """``∂(u, v)/∂P`` in pixels per metre, shape ``(N, 2, 3)``."""
        J = self.project_metric_jacobian(P).copy()
        J[..., 0, :] *= self.intrinsics.fu
        J[..., 1, :] *= self.intrinsics.fv
        return J

    def in_image(self, uv: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Mask of pixels inside the image, ``margin`` pixels from the border."""
        uv = np.asarray(uv, dtype=float)
        k = self.intrinsics
        return ((uv[..., 0] >= margin - 0.5) & (uv[..., 0] <= k.width - 0.5 - margin)
                & (uv[..., 1] >= margin - 0.5) & (uv[..., 1] <= k.height - 0.5 - margin))

    def visible(self, P: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Mask of points that are imaged and fall inside the image."""
        P = np.atleast_2d(np.asarray(P, dtype=float))
        ok = self.sees(P)
        uv = np.full(P.shape[:-1] + (2,), np.nan)
        if np.any(ok):
            uv[ok] = self.project(P[ok])
        return ok & self.in_image(uv, margin)

    def __repr__(self) -> str:
        k = self.intrinsics
        return (f'{type(self).__name__}(fu={k.fu:g}, fv={k.fv:g}, u0={k.u0:g}, '
                f'v0={k.v0:g}, {k.width}x{k.height})')
