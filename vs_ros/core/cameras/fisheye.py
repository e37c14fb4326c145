"""
Fish-eye camera, Kannala–Brandt radial polynomial (thesis 1.5–1.7, App. D.2).

``x = ρ(φ) cos θ``, ``y = ρ(φ) sin θ`` with ``φ = angle(P, +z)``,
``θ = atan2(Y, X)`` and ``ρ(φ) = k1 φ + k2 φ³ + k3 φ⁵ + k4 φ⁷ + k5 φ⁹``
(thesis 1.5, 1.6).  The equidistant model is ``ρ = k1 φ``.  Only the range
``[0, max_angle)`` where ``ρ`` increases is imaged; ``max_angle`` defaults to
the first zero of ``ρ'`` (or π).  The lift inverts ``ρ`` with a vectorised,
bracketed Newton iteration (bisection when Newton leaves the bracket).

A fish-eye has no exact single viewpoint; the thesis models it as central
((1.8) with ``(φ, ξ) = (1, 0)``), so ``xi`` is ``None`` here: it is not a
unified-model camera and features must go through the sphere.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .base import CameraModel, check_points, Intrinsics

#: odd powers of the radial polynomial (thesis 1.5)
POWERS = np.array([1, 3, 5, 7, 9])
#: rays closer than this (rad) to the back pole φ = π are not imaged
BACK_POLE_MARGIN = 1e-6
_NEWTON_ITERATIONS = 100


def monotonic_limit(k: Sequence[float]) -> float:
    """Smallest ``φ ∈ (0, π]`` with ``ρ'(φ) = 0`` (thesis 1.5), or π if none."""
    k = np.asarray(k, dtype=float)
    # ρ'(φ) = Σ p_i k_i t^{(p_i−1)/2}, t = φ²; np.roots wants the highest power first
    coeffs = (POWERS[:len(k)] * k)[::-1]
    # drop negligible leading terms (np.roots only trims exact zeros; a denormal
    # leading coefficient would give spurious huge or NaN roots)
    scale = np.abs(coeffs).max()
    while coeffs.size > 1 and abs(coeffs[0]) <= 1e-14 * scale:
        coeffs = coeffs[1:]
    roots = np.roots(coeffs)
    roots = roots[np.isfinite(roots)]
    t = roots[np.abs(roots.imag) <= 1e-12 * np.maximum(1.0, np.abs(roots))].real
    t = t[t > 0.0]
    phi = np.sqrt(t)
    phi = phi[phi <= np.pi]
    return float(phi.min()) if phi.size else float(np.pi)


class FisheyeCamera(CameraModel):
    """Kannala–Brandt fish-eye, ``ρ(φ) = Σ k_i φ^{2i−1}`` (thesis 1.5, 1.6)."""

    name = 'fisheye'
    xi = None

    def __init__(self, intrinsics: Intrinsics, k: Sequence[float] = (1.0,),
                 max_angle: float | None = None):
        """``k`` = (k1, …) with 1 to 5 terms, ``k1 > 0``; ``max_angle`` in rad from ``+z``."""
        super().__init__(intrinsics)
        try:
            k = np.asarray(k, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise ValueError(f'k must be a list of numbers, got {k!r}') from exc
        if not 1 <= k.size <= 5:
            raise ValueError(f'k needs 1 to 5 coefficients (thesis 1.5), got {k.size}')
        if not np.isfinite(k).all():
            raise ValueError(f'k must be finite, got {k}')
        if k[0] <= 0.0:
            raise ValueError(f'k1 must be > 0 (ρ increasing at the centre), got {k[0]}')
        self.k = np.concatenate([k, np.zeros(5 - k.size)])
        self.k.setflags(write=False)
        limit = min(monotonic_limit(self.k), np.pi)
        if max_angle is None:
            max_angle = limit
        if isinstance(max_angle, bool) or not math.isfinite(float(max_angle)):
            raise ValueError(f'max_angle must be a finite number, got {max_angle!r}')
        max_angle = float(max_angle)
        if not 0.0 < max_angle <= limit:
            raise ValueError(f'max_angle must be in (0, {limit:.6g}] rad (where ρ is monotonic), '
                             f'got {max_angle}')
        self.max_angle = max_angle
        self.max_radius = float(self.radial(max_angle))

    @classmethod
    def equidistant(cls, intrinsics: Intrinsics, k1: float = 1.0,
                    max_angle: float | None = None) -> 'FisheyeCamera':
        """``ρ = k1 φ`` (thesis 1.5 truncated to the first term)."""
        return cls(intrinsics, (k1,), max_angle)

    # --- the radial function ----------------------------------------------------
    def radial(self, phi) -> np.ndarray:
        """``ρ(φ)`` (thesis 1.5)."""
        phi = np.asarray(phi, dtype=float)
        p2 = phi * phi
        k1, k2, k3, k4, k5 = self.k
        return phi * (k1 + p2 * (k2 + p2 * (k3 + p2 * (k4 + p2 * k5))))

    def radial_derivative(self, phi) -> np.ndarray:
        """``ρ'(φ) = k1 + 3k2φ² + 5k3φ⁴ + 7k4φ⁶ + 9k5φ⁸`` (thesis D.7)."""
        phi = np.asarray(phi, dtype=float)
        p2 = phi * phi
        k1, k2, k3, k4, k5 = self.k
        return k1 + p2 * (3 * k2 + p2 * (5 * k3 + p2 * (7 * k4 + p2 * 9 * k5)))

    def _rho_over_sin(self, phi: np.ndarray) -> np.ndarray:
        """``ρ(φ)/sin φ``, smooth at φ = 0 (value k1)."""
        s = np.sin(phi)
        small = np.abs(phi) < 1e-8
        return np.where(small, self.k[0], self.radial(phi) / np.where(small, 1.0, s))

    def inverse_radial(self, rho) -> np.ndarray:
        """
        ``φ(ρ)`` on ``[0, max_angle]`` by bracketed Newton + bisection (thesis D.7).

        Raises ``ValueError`` for ``ρ < 0`` or ``ρ > ρ(max_angle)``.
        """
        rho = np.asarray(rho, dtype=float)
        if not np.isfinite(rho).all():
            raise ValueError('radii contain NaN or inf')
        if np.any(rho < 0.0) or np.any(rho > self.max_radius * (1.0 + 1e-12)):
            raise ValueError(f'radius outside [0, ρ(max_angle) = {self.max_radius:.6g}]: '
                             'the point is outside the fish-eye image circle')
        shape = rho.shape
        rho = rho.reshape(-1)
        phi = np.clip(rho / self.k[0], 0.0, self.max_angle)
        lo = np.zeros_like(rho)
        hi = np.full_like(rho, self.max_angle)
        active = np.arange(rho.size)
        for _ in range(_NEWTON_ITERATIONS):
            p, r, a, b = phi[active], rho[active], lo[active], hi[active]
            f = self.radial(p) - r
            a = np.where(f < 0.0, p, a)
            b = np.where(f > 0.0, p, b)
            d = self.radial_derivative(p)
            new = p - f / np.where(d > 0.0, d, 1.0)
            bad = (d <= 0.0) | (new < a) | (new > b)
            new = np.where(bad, 0.5 * (a + b), new)
            hit = np.abs(f) <= 1e-15 * (1.0 + r)
            new = np.where(hit, p, new)     # p already solves ρ(φ) = r: keep it
            phi[active], lo[active], hi[active] = new, a, b
            done = ((np.abs(new - p) <= 1e-15 * (1.0 + p)) | (b - a <= 1e-15 * (1.0 + b))
                    | hit)
            active = active[~done]
            if active.size == 0:
                break
        return phi.reshape(shape)

    # --- model ------------------------------------------------------------------
    def project_metric(self, P: np.ndarray) -> np.ndarray:
        """``ρ(φ)(cos θ, sin θ)`` (thesis 1.6); raises ``ValueError`` for ``P = 0``."""
        P = check_points(P, 3)
        rxy = np.hypot(P[..., 0], P[..., 1])
        if np.any((rxy == 0.0) & (P[..., 2] == 0.0)):
            raise ValueError('fish-eye projection undefined for P = 0')
        phi = np.arctan2(rxy, P[..., 2])
        theta = np.arctan2(P[..., 1], P[..., 0])
        rho = self.radial(phi)
        return np.stack([rho * np.cos(theta), rho * np.sin(theta)], axis=-1)

    def project_metric_jacobian(self, P: np.ndarray) -> np.ndarray:
        """
        ``∂(x, y)/∂P`` of thesis 1.6, continuous on the optical axis.

        With ``c = (cos θ, sin θ)``: ``ρ' c ∂φ/∂P + (ρ/(‖P‖ sin φ)) (I − c cᵀ)`` on (X, Y),
        ``∂φ/∂P = (Z c, −‖P_xy‖)/‖P‖²``.
        """
        P = check_points(P, 3)
        r2 = np.sum(P * P, axis=-1)
        if np.any(r2 == 0.0):
            raise ValueError('fish-eye projection Jacobian undefined for P = 0')
        r = np.sqrt(r2)
        rxy = np.hypot(P[..., 0], P[..., 1])
        phi = np.arctan2(rxy, P[..., 2])
        if np.any(np.pi - phi < BACK_POLE_MARGIN):
            raise ValueError('fish-eye projection Jacobian undefined at the back pole φ = π')
        safe = np.where(rxy > 0.0, rxy, 1.0)
        c = np.where((rxy > 0.0)[..., None], P[..., :2] / safe[..., None], np.array([1.0, 0.0]))
        dphi = np.concatenate([P[..., 2:3] * c, -rxy[..., None]], axis=-1) / r2[..., None]
        J = self.radial_derivative(phi)[..., None, None] * c[..., :, None] * dphi[..., None, :]
        g = self._rho_over_sin(phi) / r
        proj = np.eye(2) - c[..., :, None] * c[..., None, :]
        J[..., :, :2] += g[..., None, None] * proj
        return J

    def lift_metric(self, m: np.ndarray) -> np.ndarray:
        """
        ``(sin φ cos θ, sin φ sin θ, cos φ)`` with ``φ = ρ⁻¹(‖m‖)`` (thesis D.7, digest §1.6).

        Raises ``ValueError`` outside the image circle ``‖m‖ ≤ ρ(max_angle)``.
        """
        m = check_points(m, 2, 'image points')
        rho = np.linalg.norm(m, axis=-1)
        phi = self.inverse_radial(rho)
        safe = np.where(rho > 0.0, rho, 1.0)
        c = np.where((rho > 0.0)[..., None], m / safe[..., None], 0.0)
        return np.concatenate([np.sin(phi)[..., None] * c, np.cos(phi)[..., None]], axis=-1)

    def sphere_area_weight(self, m: np.ndarray) -> np.ndarray:
        """``dA_sphere/dA_image = sin φ/(ρ(φ) ρ'(φ))`` (thesis D.7; ``ρ = ‖m‖``)."""
        m = check_points(m, 2, 'image points')
        phi = self.inverse_radial(np.linalg.norm(m, axis=-1))
        d = self.radial_derivative(phi)
        if np.any(d <= 0.0):
            raise ValueError("area weight singular where ρ'(φ) = 0 (edge of the image circle)")
        return 1.0 / (self._rho_over_sin(phi) * d)

    # --- validity ---------------------------------------------------------------
    def sees(self, P: np.ndarray) -> np.ndarray:
        """Rays with ``φ < max_angle`` (and away from the back pole)."""
        P = np.asarray(P, dtype=float)
        ok = np.isfinite(P).all(axis=-1) & (np.linalg.norm(P, axis=-1) > 0.0)
        Pz = np.where(ok[..., None], P, 1.0)
        phi = np.arctan2(np.hypot(Pz[..., 0], Pz[..., 1]), Pz[..., 2])
        return ok & (phi < self.max_angle) & (phi < np.pi - BACK_POLE_MARGIN)

    def can_lift_metric(self, m: np.ndarray) -> np.ndarray:
        """Image points inside the image circle of radius ``ρ(max_angle)``."""
        m = check_points(m, 2, 'image points')
        rho = np.linalg.norm(m, axis=-1)
        ok = rho < self.max_radius
        if self.max_angle > np.pi - BACK_POLE_MARGIN:
            ok &= rho < self.radial(np.pi - BACK_POLE_MARGIN)
        return ok

    def __repr__(self) -> str:
        """Short description with the k coefficients."""
        ks = ', '.join(f'{v:g}' for v in self.k)
        return super().__repr__()[:-1] + f', k=({ks}))'
