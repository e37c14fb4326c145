"""
3D-circle features (thesis §2.5, App. F; digest §3.5).

A circle ``C(S, P)`` is the intersection of the sphere ``S(O, R)`` with the
plane through O of normal ``n_P`` (2.108); its plane is ``n·P = 1`` with
``n = n_P/(n_P·O)`` (F.2), and ``K = ‖O‖² − R²``.

* Perspective image: an ellipse (2.109; the text prints ``2n_yO_z`` in e5,
  the correct term is ``2n_zO_z``), characterised by Chaumette's
  ``s1 = (g_x, g_y, 4n20, 4n11, 4n02)`` (2.110) — :class:`CircleEllipseMoments`.
* Spherical image: the unit sphere ∩ the quadric (2.112) (same e5 fix).  The
  new features use the spherical moments of the disc's image:
  ``s_n1 = (η g_d, φ_x, φ_y)`` (2.113) or ``s_n2 = (η g_d, φ_y, φ_z)`` (2.114)
  — :class:`CircleSphericalMoments`.  For a circle ``η g_d`` is *not* O/R
  (digest §3.5), so its matrix is the full chain rule (2.106) × (2.82–2.84).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Feature, FeatureError, SingularConfiguration
from .moments import (centroid, centroid_interaction_matrix, Moments, moments_interaction, REGION,
                      rotation_angles, rotation_angles_interaction_matrix,
                      sphere_centre_from_centroid, sphere_centre_from_centroid_jacobian,
                      spherical_moments)
from .spheres import (ellipse_moments_from_conic, ellipse_moments_interaction_matrix,
                      EllipseMomentEstimates)
from ..geometry.vectors import cross

#: |n̂_P · O| / ‖O‖ below this: the camera is (nearly) in the circle's plane
MIN_PLANE_OFFSET = 1e-9


@dataclass(frozen=True)
class Circle3D:
    """A 3D circle: centre (3,), unit plane normal (3,), radius > 0 (thesis 2.108)."""

    centre: np.ndarray
    normal: np.ndarray
    radius: float

    def __post_init__(self):
        c = np.asarray(self.centre, dtype=float).reshape(-1)
        n = np.asarray(self.normal, dtype=float).reshape(-1)
        finite = np.isfinite(c).all() and np.isfinite(n).all()
        if c.shape != (3,) or n.shape != (3,) or not finite:
            raise FeatureError('circle centre and normal must be finite 3-vectors')
        nn = np.linalg.norm(n)
        if nn == 0:
            raise FeatureError('circle normal must be non-zero')
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise FeatureError(f'circle radius must be finite and > 0, got {self.radius!r}')
        object.__setattr__(self, 'centre', c)
        object.__setattr__(self, 'normal', n / nn)
        object.__setattr__(self, 'radius', float(self.radius))

    def transformed(self, aTb: np.ndarray) -> 'Circle3D':
        """Return the same circle expressed in frame a, given the pose ``aTb``."""
        aTb = np.asarray(aTb, dtype=float)
        Rm = aTb[:3, :3]
        return Circle3D(Rm @ self.centre + aTb[:3, 3], Rm @ self.normal, self.radius)


def _as_circle(geometry) -> Circle3D:
    if isinstance(geometry, Circle3D):
        return geometry
    try:
        return Circle3D(*geometry)
    except TypeError:
        raise FeatureError('circle geometry must be a Circle3D or (centre, normal, radius)') \
            from None


def circle_plane(circle) -> np.ndarray:
    """``n = n_P/(n_P·O)``: the circle's plane is ``n·P = 1`` (thesis 2.109, F.2)."""
    c = _as_circle(circle)
    d = float(c.normal @ c.centre)
    if abs(d) < MIN_PLANE_OFFSET * max(np.linalg.norm(c.centre), 1e-300):
        raise SingularConfiguration("the camera centre lies in the circle's plane "
                                    '(its image degenerates to a segment)')
    return c.normal / d


def _check_outside(c: Circle3D) -> None:
    if np.linalg.norm(c.centre) <= c.radius * (1.0 + 1e-9):
        raise SingularConfiguration("the camera is inside the circle's sphere S(O, R)")


def circle_image_conic(circle) -> np.ndarray:
    """
    Perspective ellipse ``(e0…e5)`` of the circle (thesis 2.109, with e5 = n_z²K + 1 − 2n_zO_z).

    Homogenising ``‖P‖² − 2O·P + K = 0`` with ``n·P = 1`` and ``P = Z(x, y, 1)``.
    """
    c = _as_circle(circle)
    n = circle_plane(c)
    cO = c.centre
    K = cO @ cO - c.radius ** 2
    nx, ny, nz = n
    Ox, Oy, Oz = cO
    return np.array([nx * nx * K + 1 - 2 * nx * Ox,
                     ny * ny * K + 1 - 2 * ny * Oy,
                     nx * ny * K - ny * Ox - nx * Oy,
                     nx * nz * K - nz * Ox - nx * Oz,
                     ny * nz * K - nz * Oy - ny * Oz,
                     nz * nz * K + 1 - 2 * nz * Oz])


def circle_sphere_quadric(circle) -> np.ndarray:
    """
    ``(e0…e5)`` of the spherical image ``1 + e0p_x² + … + e5p_z² = 0``, ‖p_s‖ = 1 (2.112).

    The same as (2.109) without the ``+1`` terms (they become ``‖p_s‖² = 1``).
    """
    e = circle_image_conic(circle)
    return e - np.array([1.0, 1.0, 0.0, 0.0, 0.0, 1.0])


def circle_ellipse_moments(circle) -> np.ndarray:
    """``μ = (g_x, g_y, n20, n11, n02)`` of the perspective image (needs the circle in front)."""
    c = _as_circle(circle)
    _check_outside(c)
    nz = c.normal[2]
    if c.centre[2] - c.radius * np.sqrt(max(0.0, 1.0 - nz * nz)) <= 1e-9:
        raise FeatureError('part of the circle is not in front of the perspective camera')
    return ellipse_moments_from_conic(circle_image_conic(c))


def disc_quadrature(circle, n_radial: int = 32, n_azimuth: int = 64):
    """
    Nodes ``p_s`` (N, 3) and solid-angle weights of the disc's spherical image.

    ``ds = |n_P·P| / ‖P‖³ dA`` over the disc ``P = O + ρ(cos t e1 + sin t e2)``
    (Gauss–Legendre in ρ, trapezoid in t).  Ground truth for the region
    moments of (2.61); the camera must not be in the plane.
    """
    c = _as_circle(circle)
    circle_plane(c)
    _check_outside(c)
    nP = c.normal
    helper = np.eye(3)[int(np.argmin(np.abs(nP)))]
    e1 = cross(nP, helper)
    e1 /= np.linalg.norm(e1)
    e2 = cross(nP, e1)
    x, wx = np.polynomial.legendre.leggauss(int(n_radial))
    rho = 0.5 * c.radius * (x + 1.0)
    wr = 0.5 * c.radius * wx * rho
    t = 2.0 * np.pi * np.arange(int(n_azimuth)) / int(n_azimuth)
    Rr, T = np.meshgrid(rho, t, indexing='ij')
    P = c.centre + Rr[..., None] * (np.cos(T)[..., None] * e1 + np.sin(T)[..., None] * e2)
    P = P.reshape(-1, 3)
    d = np.linalg.norm(P, axis=1)
    w = np.repeat(wr, t.size) * (2.0 * np.pi / t.size) * abs(nP @ c.centre) / d ** 3
    return P / d[:, None], w


def circle_spherical_moments(circle, order: int = 4) -> Moments:
    """Spherical moments of the disc's image up to ``order`` (by :func:`disc_quadrature`)."""
    ps, w = disc_quadrature(circle)
    return spherical_moments(ps, w, order)


class CircleEllipseMoments(Feature):
    """Chaumette's ``s1 = (g_x, g_y, 4n20, 4n11, 4n02)`` of the perspective ellipse (2.110)."""

    name = 'circle_s1'
    cameras = frozenset({'perspective'})

    def labels(self) -> tuple[str, ...]:
        return ('gx', 'gy', 'n20x4', 'n11x4', 'n02x4')

    @staticmethod
    def from_ellipse_moments(mu) -> np.ndarray:
        """``s1`` from metric moments ``(g_x, g_y, n20, n11, n02)``."""
        mu = np.asarray(mu, dtype=float).reshape(-1)
        if mu.shape != (5,) or not np.isfinite(mu).all():
            raise FeatureError(f'expected 5 finite ellipse moments, got {mu!r}')
        return np.array([mu[0], mu[1], 4 * mu[2], 4 * mu[3], 4 * mu[4]])

    def from_geometry(self, geometry) -> np.ndarray:
        """``s1`` from the circle in the camera frame (moments of the conic 2.109)."""
        return self.from_ellipse_moments(circle_ellipse_moments(geometry))

    def interaction_matrix(self, s, estimates) -> np.ndarray:
        """
        Thesis 2.110 (rows of 2.43 and L_4n11) with the plane ``n`` of the estimates.

        ``estimates``: an :class:`EllipseMomentEstimates` (its μ is ignored —
        ``s`` carries the moments) or just the plane parameters ``n`` (3,).
        Rank 5 except when the image is a centred circle (rank 3).
        """
        s = np.asarray(s, dtype=float).reshape(-1)
        if s.shape != (5,) or not np.isfinite(s).all():
            raise FeatureError(f'circle s1 has 5 finite components, got {s!r}')
        n = estimates.n if isinstance(estimates, EllipseMomentEstimates) else estimates
        mu = np.array([s[0], s[1], s[2] / 4, s[3] / 4, s[4] / 4])
        return ellipse_moments_interaction_matrix(mu, n)


class CircleSphericalMoments(Feature):
    """``s_n1 = (η g_d, φ_x, φ_y)`` (2.113) or ``s_n2 = (η g_d, φ_y, φ_z)`` (2.114), 3D circle."""

    name = 'circle_spherical_moments'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def __init__(self, angles: str = 'xy'):
        if angles not in ('xy', 'yz'):
            raise ValueError(f"angles must be 'xy' (s_n1, 2.113) or 'yz' (s_n2, 2.114), "
                             f'got {angles!r}')
        self.angles = angles
        self._idx = [0, 1] if angles == 'xy' else [1, 2]

    def labels(self) -> tuple[str, ...]:
        names = ('phi_x', 'phi_y', 'phi_z')
        return ('eta_gx', 'eta_gy', 'eta_gz') + tuple(names[i] for i in self._idx)

    def angular(self) -> np.ndarray:
        return np.array([False, False, False, True, True])

    def from_moments(self, m: Moments) -> np.ndarray:
        """From region moments of order ≤ 2 (samples with area weights, 2.61–2.63)."""
        return np.concatenate([sphere_centre_from_centroid(centroid(m)),
                               rotation_angles(m)[self._idx]])

    def from_geometry(self, geometry) -> np.ndarray:
        """From the circle in the camera frame (quadrature of its spherical image)."""
        return self.from_moments(circle_spherical_moments(geometry, 2))

    def interaction_matrix(self, s, estimates) -> np.ndarray:
        """
        Rows from (2.106) × (2.82–2.84) and (2.98–2.100) for a region on ``n·P = 1``.

        ``estimates = (m, n)``: the measured moments up to order 4 and the
        (estimated) plane parameters ``n = n_P/(n_P·O)``.
        """
        try:
            m, n = estimates
        except (TypeError, ValueError):
            raise FeatureError('estimates must be (moments up to order 4, n)') from None
        Lm = moments_interaction(m, n, REGION, 2)
        g = centroid(m)
        Ls = sphere_centre_from_centroid_jacobian(g) @ centroid_interaction_matrix(m, Lm)
        La = rotation_angles_interaction_matrix(m, Lm)[self._idx]
        return np.vstack([Ls, La])
