"""
Common interface of every central camera model (thesis §1.1, digest §1).

A model maps a 3D point ``cP`` in the camera (optical) frame to a *metric*
image point ``m = (x, y)`` and then to pixels with the intrinsics
``a = (fu, fv, u0, v0)`` (thesis 1.9).  Every model can *lift* an image point
back to the unit sphere (digest §1.6), which is what makes the features of
the thesis camera-agnostic.

All methods are vectorised: points are ``(N, 3)`` arrays, image points
``(N, 2)``.  A single point ``(3,)`` / ``(2,)`` is accepted and returned with
the same leading shape.

Validity is split in two: :meth:`CameraModel.sees` (the ray is imaged by the
optics: field of view, central dead zone) and :meth:`CameraModel.in_image`
(the pixel lies on the sensor).  :meth:`CameraModel.can_lift_metric` is the
image-side twin of :meth:`CameraModel.sees`.  Non-finite input raises
``ValueError``; so does projecting a ray whose projection is undefined.

Pixel units: the area weight :meth:`CameraModel.sphere_area_weight` is
``dA_sphere / dA_image`` in *metric* image units; per pixel it is that value
divided by ``fu·fv`` (:meth:`CameraModel.sphere_area_weight_pixels`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from ..geometry.vectors import cross


def check_points(a, dim: int, what: str = 'points') -> np.ndarray:
    """Return ``a`` as a float ``(..., dim)`` array; raise ``ValueError`` if not finite."""
    a = np.asarray(a, dtype=float)
    if a.ndim == 0 or a.shape[-1] != dim:
        raise ValueError(f'{what}: expected shape (..., {dim}), got {a.shape}')
    if not np.isfinite(a).all():
        raise ValueError(f'{what} contain NaN or inf')
    return a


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
        """Validate: finite values, positive focal lengths and image size."""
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
    #: unified-model mirror parameter ξ (thesis 1.3); ``None`` for non-unified models
    xi: float | None = None
    #: largest angle (rad) between an imaged ray and the optical axis ``+z``
    max_angle: float = np.pi

    def __init__(self, intrinsics: Intrinsics):
        """Keep the pixel intrinsics (thesis 1.9)."""
        self.intrinsics = intrinsics

    # --- pixels <-> metric image coordinates (thesis 1.9) -------------------
    def _pixel_map(self) -> tuple:
        """
        ``(intrinsics, (u0, v0), (fu, fv))`` as arrays, cached per intrinsics object.

        The per-frame conversions are then two ufuncs on the whole ``(..., 2)``
        array, with exactly the same operations (bit-for-bit) as per column.
        """
        k = self.intrinsics
        c = self.__dict__.get('_pixel_map_cache')
        if c is None or c[0] is not k:
            c = self._pixel_map_cache = (k, np.array([k.u0, k.v0]), np.array([k.fu, k.fv]))
        return c

    def metric_to_pixel(self, m: np.ndarray) -> np.ndarray:
        """``u = fu x + u0``, ``v = fv y + v0`` (thesis 1.9)."""
        m = np.asarray(m, dtype=float)
        if m.ndim and m.shape[-1] == 2:
            _, c, f = self._pixel_map()
            out = np.multiply(m, f)
            out += c
            return out
        k = self.intrinsics
        return np.stack([k.fu * m[..., 0] + k.u0, k.fv * m[..., 1] + k.v0], axis=-1)

    def pixel_to_metric(self, uv: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`metric_to_pixel` (digest §1.5)."""
        uv = np.asarray(uv, dtype=float)
        if uv.ndim and uv.shape[-1] == 2:
            _, c, f = self._pixel_map()
            out = np.subtract(uv, c)
            out /= f
            return out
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

    def can_lift_metric(self, m: np.ndarray) -> np.ndarray:
        """Mask of metric image points that are images of rays the model :meth:`sees`."""
        m = check_points(m, 2, 'image points')
        return np.ones(m.shape[:-1], dtype=bool)

    def can_lift(self, uv: np.ndarray) -> np.ndarray:
        """Pixel version of :meth:`can_lift_metric`."""
        return self.can_lift_metric(self.pixel_to_metric(check_points(uv, 2, 'pixels')))

    def sphere_area_weight(self, m: np.ndarray) -> np.ndarray:
        """
        ``dA_sphere / dA_image`` at metric image points ``m`` (thesis D.3).

        Subclasses give the closed form; this fallback is the numeric one.
        """
        return self.numeric_sphere_area_weight(m)

    def sphere_area_weight_pixels(self, uv: np.ndarray) -> np.ndarray:
        """``dA_sphere / dA_pixel`` at pixels: :meth:`sphere_area_weight` over ``fu·fv``."""
        k = self.intrinsics
        return self.sphere_area_weight(self.pixel_to_metric(check_points(uv, 2, 'pixels'))) / (
            k.fu * k.fv)

    def numeric_sphere_area_weight(self, m: np.ndarray, h: float = 1e-6) -> np.ndarray:
        """``‖∂ψ/∂x × ∂ψ/∂y‖`` of the lift ``ψ`` by central differences (thesis D.3)."""
        m = check_points(m, 2, 'image points')
        ex = np.array([h, 0.0])
        ey = np.array([0.0, h])
        dx = (self.lift_metric(m + ex) - self.lift_metric(m - ex)) / (2.0 * h)
        dy = (self.lift_metric(m + ey) - self.lift_metric(m - ey)) / (2.0 * h)
        return np.linalg.norm(cross(dx, dy), axis=-1)

    def pixels_to_metric_py(self, uv: list) -> list:
        """
        :meth:`pixel_to_metric` of a flat list ``[u0, v0, u1, v1, …]`` in plain Python.

        The same operations (``(u − u0)/fu``), bit for bit; for the nodes' few points
        per frame, where a list is cheaper than any sequence of numpy calls.
        """
        k = self.intrinsics
        u0, v0, fu, fv = k.u0, k.v0, k.fu, k.fv
        out = []
        for i in range(0, len(uv), 2):
            out += ((uv[i] - u0) / fu, (uv[i + 1] - v0) / fv)
        return out

    def lift_pixels_py(self, uv: list) -> list | None:
        """
        :meth:`lift` of a flat pixel list in plain Python: ``[(px, py, pz), …]``.

        None when the model has no scalar form here (the caller then takes
        :meth:`lift`); models override it with the same formula as their
        :meth:`lift_metric`.
        """
        return None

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
        """Model name and intrinsics."""
        k = self.intrinsics
        return (f'{type(self).__name__}(fu={k.fu:g}, fv={k.fv:g}, u0={k.u0:g}, '
                f'v0={k.v0:g}, {k.width}x{k.height})')
