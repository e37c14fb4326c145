"""
Unified central catadioptric camera (Geyer–Daniilidis / Barreto; thesis 1.3, 1.8, A.1).

Spherical projection ``p_s = P/‖P‖`` followed by a perspective projection from
``(0, 0, −ξ)`` onto the plane ``z = 1``: ``x = p_sx/(p_sz + ξ)``,
``y = p_sy/(p_sz + ξ)`` (thesis 1.3).  ``ξ = 0`` is the pinhole camera,
``ξ = 1`` the paracatadioptric (stereographic) one; the lift (thesis A.1, the
``+`` root of A.4) needs ``0 ≤ ξ ≤ 1``.  The mirror parameter φ only enters
the generalised focal ``fu = (φ − ξ)·f·l_u`` (see :mod:`.mirrors`), so it is
kept for bookkeeping.

Validity (:meth:`UnifiedCamera.sees`): ``p_sz + ξ > 0`` (the mirror's field
of view, thesis §1.1.3), an optional tighter ``max_angle`` from the optical
axis ``+z``, and the central dead zone of catadioptric sensors (thesis
Fig. 1.4, §3.1) either as a radius in pixels about the principal point
(``dead_zone_px``) or as a minimum angle from the axis (``dead_zone_angle``,
rad; rays closer to ``+z`` than this are hidden by the camera's reflection).
"""

from __future__ import annotations

import math

import numpy as np

from .base import CameraModel, check_points, Intrinsics
from .mirrors import generalised_focal, mirror_parameters

#: rays with ``p_sz + ξ`` below this are not imaged (the projection blows up)
MIN_DENOMINATOR = 1e-9


def _finite(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f'{name} must be a number, got {value!r}')
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f'{name} must be finite, got {value}')
    return value


class UnifiedCamera(CameraModel):
    """Unified model with mirror parameters ξ ∈ [0, 1] and φ (thesis 1.3, Table 1.2)."""

    name = 'unified'

    def __init__(self, intrinsics: Intrinsics, xi: float, phi: float | None = None,
                 dead_zone_px: float = 0.0, dead_zone_angle: float = 0.0,
                 max_angle: float | None = None):
        """Build the model; ``max_angle`` defaults to the mirror limit ``arccos(−ξ)``."""
        super().__init__(intrinsics)
        xi = _finite('xi', xi)
        if not 0.0 <= xi <= 1.0:
            raise ValueError(f'xi must be in [0, 1] for the unified model lift, got {xi}')
        self.xi = xi
        self.phi = None if phi is None else _finite('phi', phi)
        self.dead_zone_px = _finite('dead_zone_px', dead_zone_px)
        if self.dead_zone_px < 0.0:
            raise ValueError(f'dead_zone_px must be >= 0, got {dead_zone_px}')
        limit = self.fov_limit
        self.max_angle = limit if max_angle is None else _finite('max_angle', max_angle)
        if not 0.0 < self.max_angle <= limit:
            raise ValueError(f'max_angle must be in (0, arccos(-xi) = {limit:.6g}] rad, '
                             f'got {self.max_angle}')
        self.dead_zone_angle = _finite('dead_zone_angle', dead_zone_angle)
        if not 0.0 <= self.dead_zone_angle < self.max_angle:
            raise ValueError(f'dead_zone_angle must be in [0, max_angle), '
                             f'got {self.dead_zone_angle}')

    @property
    def fov_limit(self) -> float:
        """Angle from ``+z`` where ``p_sz + ξ = 0``: ``arccos(−ξ)`` (thesis 1.3)."""
        return float(np.arccos(-self.xi))

    @classmethod
    def from_mirror(cls, mirror: str, f_m: float, d_m: float | None = None, *,
                    f: float, l_u: float, l_v: float | None = None,
                    u0: float | None = None, v0: float | None = None,
                    width: int = 640, height: int = 480, **validity) -> 'UnifiedCamera':
        """
        Model of a mirror + camera from Table 1.2 and ``fu = |φ − ξ| f l_u`` (thesis §1.1.4).

        ``f`` in metres (orthographic magnification for the paraboloid), ``l_u``,
        ``l_v`` in pixels per metre; see :mod:`.mirrors` for the unit reading.
        ``validity`` goes to the constructor (``dead_zone_px``, …).
        """
        xi, phi = mirror_parameters(mirror, f_m, d_m)
        l_v = l_u if l_v is None else l_v
        u0 = (width - 1) / 2.0 if u0 is None else u0
        v0 = (height - 1) / 2.0 if v0 is None else v0
        intr = Intrinsics(generalised_focal(xi, phi, f, l_u), generalised_focal(xi, phi, f, l_v),
                          u0, v0, width, height)
        return cls(intr, xi, phi, **validity)

    # --- model ----------------------------------------------------------------
    def project_metric(self, P: np.ndarray) -> np.ndarray:
        """
        ``(X, Y)/(Z + ξ‖P‖)``, i.e. thesis 1.3 on ``p_s = P/‖P‖``.

        Raises ``ValueError`` where undefined (``P = 0`` or ``p_sz + ξ = 0``);
        rays with ``p_sz + ξ < 0`` get the algebraic value and :meth:`sees` rejects them.
        """
        P = check_points(P, 3)
        r = np.linalg.norm(P, axis=-1)
        den = P[..., 2] + self.xi * r
        if np.any(r == 0.0) or np.any(den == 0.0):
            raise ValueError('unified projection undefined for P = 0 or p_sz + xi = 0')
        return P[..., :2] / den[..., None]

    def project_metric_jacobian(self, P: np.ndarray) -> np.ndarray:
        """``∂(x, y)/∂P`` of thesis 1.3: ``e_i/D − P_i (e_z + ξ P/‖P‖)/D²``, ``D = Z + ξ‖P‖``."""
        P = check_points(P, 3)
        r = np.linalg.norm(P, axis=-1)
        den = P[..., 2] + self.xi * r
        if np.any(r == 0.0) or np.any(den == 0.0):
            raise ValueError('unified projection Jacobian undefined for P = 0 or p_sz + xi = 0')
        dD = self.xi * P / r[..., None]
        dD[..., 2] += 1.0
        J = -P[..., :2, None] * dD[..., None, :] / (den ** 2)[..., None, None]
        J[..., 0, 0] += 1.0 / den
        J[..., 1, 1] += 1.0 / den
        return J

    def lift_metric(self, m: np.ndarray) -> np.ndarray:
        """
        Thesis A.1: ``k = (ξ + λ_ξ)/(ρ² + 1)``, ``p_s = (k x, k y, k − ξ)``.

        ``λ_ξ = √(1 + (1 − ξ²)ρ²)``, ``ρ² = x² + y²``: the ``+`` root of A.4.
        """
        m = check_points(m, 2, 'image points')
        rho2 = np.sum(m * m, axis=-1)
        lam = np.sqrt(1.0 + (1.0 - self.xi ** 2) * rho2)
        k = (self.xi + lam) / (rho2 + 1.0)
        return np.concatenate([k[..., None] * m, (k - self.xi)[..., None]], axis=-1)

    def lift_pixels_py(self, uv: list) -> list:
        """:meth:`lift` in plain Python, thesis A.1 as :meth:`lift_metric` writes it."""
        m = self.pixels_to_metric_py(uv)
        xi = self.xi
        c = 1.0 - xi ** 2
        sqrt = math.sqrt
        out = []
        for i in range(0, len(m), 2):
            x, y = m[i], m[i + 1]
            rho2 = x * x + y * y
            k = (xi + sqrt(1.0 + c * rho2)) / (rho2 + 1.0)
            out.append((k * x, k * y, k - xi))
        return out

    def sphere_area_weight(self, m: np.ndarray) -> np.ndarray:
        """``dA_sphere/dA_image = (ξ + p_sz)³/(ξ p_sz + 1)`` (thesis 2.63, D.2)."""
        psz = self.lift_metric(m)[..., 2]
        return (self.xi + psz) ** 3 / (self.xi * psz + 1.0)

    # --- validity ---------------------------------------------------------------
    def _angular_ok(self, cos_axis: np.ndarray) -> np.ndarray:
        ok = cos_axis + self.xi > MIN_DENOMINATOR
        if self.max_angle < self.fov_limit:
            ok &= cos_axis >= np.cos(self.max_angle)
        if self.dead_zone_angle > 0.0:
            ok &= cos_axis <= np.cos(self.dead_zone_angle)
        return ok

    def _outside_dead_zone_px(self, m: np.ndarray) -> np.ndarray:
        if self.dead_zone_px <= 0.0:
            return np.ones(m.shape[:-1], dtype=bool)
        k = self.intrinsics
        return np.hypot(k.fu * m[..., 0], k.fv * m[..., 1]) >= self.dead_zone_px

    def sees(self, P: np.ndarray) -> np.ndarray:
        """Rays inside the mirror's field of view and outside the central dead zone."""
        P = np.asarray(P, dtype=float)
        r = np.linalg.norm(P, axis=-1)
        ok = np.isfinite(P).all(axis=-1) & (r > 0.0)
        c = np.where(ok, P[..., 2] / np.where(ok, r, 1.0), -2.0)
        ok &= self._angular_ok(c)
        if self.dead_zone_px > 0.0:
            den = np.where(ok, c + self.xi, 1.0)
            unit = np.where(ok[..., None], P / np.where(ok, r, 1.0)[..., None], 0.0)
            ok &= self._outside_dead_zone_px(unit[..., :2] / den[..., None])
        return ok

    def can_lift_metric(self, m: np.ndarray) -> np.ndarray:
        """Image points whose lifted ray :meth:`sees` accepts."""
        m = check_points(m, 2, 'image points')
        return self._angular_ok(self.lift_metric(m)[..., 2]) & self._outside_dead_zone_px(m)

    def __repr__(self) -> str:
        """Short description with ξ."""
        return super().__repr__()[:-1] + f', xi={self.xi:g})'
