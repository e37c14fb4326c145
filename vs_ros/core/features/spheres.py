"""
Sphere features (thesis §2.3, App. C; digest §3.3).

A sphere ``S(O, R)`` seen from the camera centre C projects on the unit
sphere to a dome whose rim is the circle ``O·p_s = K_O``, ``K_O = √(‖O‖²−R²)``
(thesis 2.45–2.50), with radius ``r = R/‖O‖`` and apex ``o_s = O/‖O‖``.  On a
perspective or unified (ξ) image plane the rim is an ellipse (2.41, 2.55),
measured through its moments ``μ = (g_x, g_y, n20, n11, n02)`` in metric
units.

Families:

* :class:`SphereEllipseMoments` — Chaumette's ``s1 = (g_x, g_y, 2(n20+n02))``
  (2.42–2.43, perspective only).
* :class:`SphereDome` — Cowan's ``s2 = (r, o_s)`` (2.51).
* :class:`SphereCentre` — the new ``s_n1 = o_s/r = cO/R`` (2.52), from the
  ellipse moments for any ξ ∈ [0, 1] (2.56–2.58) or from spherical moments
  (2.105, see :mod:`.moments`).
* :class:`SphereCylindrical` — ``s_n2 = (ρ, θ, o_sz/r)`` (2.53), for sensors
  with a central dead zone (θ angular; ρ = 0 is singular).

Also the ellipse-moment interaction matrices (2.43, reconstructed in digest
§3.3a) shared with 3D circles, and Theorem 3.2's eigenvalues.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Feature, FeatureError, SingularConfiguration
from .moments import (cap_quadrature, centroid, Moments, sphere_centre_from_centroid,
                      spherical_moments)
from ..geometry.se3 import skew

#: a sphere whose image radius r = R/‖O‖ exceeds this is treated as containing the camera
MAX_IMAGE_RADIUS = 1.0 - 1e-9
#: ρ below this makes the cylindrical chart singular
MIN_RHO = 1e-9

ALL_CAMERAS = frozenset({'perspective', 'unified', 'fisheye'})
_UNIT3 = np.eye(3, dtype=int)
CONIC_CAMERAS = frozenset({'perspective', 'unified'})


# --------------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class Sphere:
    """A sphere ``S(O, R)``: centre (3,) in some frame and radius R > 0 (thesis 2.40)."""

    centre: np.ndarray
    radius: float

    def __post_init__(self):
        c = np.asarray(self.centre, dtype=float).reshape(-1)
        if c.shape != (3,) or not np.isfinite(c).all():
            raise FeatureError(f'sphere centre must be a finite 3-vector, got {self.centre!r}')
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise FeatureError(f'sphere radius must be finite and > 0, got {self.radius!r}')
        object.__setattr__(self, 'centre', c)
        object.__setattr__(self, 'radius', float(self.radius))

    def transformed(self, aTb: np.ndarray) -> 'Sphere':
        """Return the same sphere with its centre mapped by the pose ``aTb`` (frame b → a)."""
        aTb = np.asarray(aTb, dtype=float)
        return Sphere(aTb[:3, :3] @ self.centre + aTb[:3, 3], self.radius)


def _as_sphere(geometry) -> tuple[np.ndarray, float]:
    """Accept a :class:`Sphere` or an ``(O, R)`` pair; check the camera is outside."""
    if isinstance(geometry, Sphere):
        cO, R = geometry.centre, geometry.radius
    else:
        try:
            cO, R = geometry
        except (TypeError, ValueError):
            raise FeatureError('sphere geometry must be a Sphere or an (O, R) pair') from None
        sph = Sphere(cO, R)
        cO, R = sph.centre, sph.radius
    if np.linalg.norm(cO) * MAX_IMAGE_RADIUS <= R:
        raise SingularConfiguration('the sphere contains the camera centre (‖O‖ <= R)')
    return cO, R


def dome_parameters(cO: np.ndarray, R: float) -> tuple[float, np.ndarray]:
    """``(r, o_s)``: the dome's rim radius ``R/‖O‖`` and apex ``O/‖O‖`` (thesis 2.50–2.51)."""
    cO, R = _as_sphere((cO, R))
    d = float(np.linalg.norm(cO))
    return R / d, cO / d


def limb_plane(cO: np.ndarray, R: float) -> np.ndarray:
    """``n = O/(‖O‖² − R²)``: the rim lies on the plane ``n·P = 1`` (thesis 2.43, 2.47)."""
    cO, R = _as_sphere((cO, R))
    return cO / (cO @ cO - R * R)


def sphere_dome_moments(cO, R) -> Moments:
    """
    Closed-form moments of order ≤ 2 of a sphere's dome (thesis App. E, E.1–E.9).

    ``m000 = 2π(1 − c)``, ``m_1 = π r² o_s``, ``M_s = V Λ Vᵀ`` with eigenvalues
    ``π(2/3 − c + c³/3)`` (double, ⊥ o_s) and ``(2π/3)(1 − c³)`` (along o_s),
    ``c = √(1 − r²)``, ``r = R/‖O‖``.
    """
    r, os_ = dome_parameters(cO, R)
    c = np.sqrt(1.0 - r * r)
    omc = r * r / (1.0 + c)                                  # 1 − c, no cancellation
    lam_perp = np.pi * omc * omc * (2.0 + c) / 3.0           # = π(2/3 − c + c³/3)
    lam_axis = 2.0 * np.pi / 3.0 * omc * (1.0 + c + c * c)   # = (2π/3)(1 − c³)
    M = lam_perp * np.eye(3) + (lam_axis - lam_perp) * np.outer(os_, os_)
    m1 = np.pi * r * r * os_
    out = {(0, 0, 0): 2.0 * np.pi * r * r / (1.0 + c)}     # 1 − c without cancellation
    for a in range(3):
        out[tuple(_UNIT3[a])] = float(m1[a])
    for a in range(3):
        for b in range(a, 3):
            out[tuple(_UNIT3[a] + _UNIT3[b])] = float(M[a, b])
    return out


def sphere_dome_moments_quadrature(cO, R, order: int) -> Moments:
    """Moments of a sphere's dome of any order, by :func:`cap_quadrature` (checks App. E)."""
    r, os_ = dome_parameters(cO, R)
    ps, w = cap_quadrature(os_, np.arcsin(r), n_polar=max(12, order + 8),
                           n_azimuth=max(24, 2 * order + 16))
    return spherical_moments(ps, w, order)


def _check_xi(xi: float) -> float:
    xi = float(xi)
    if not (np.isfinite(xi) and 0.0 <= xi <= 1.0):
        raise FeatureError(f'the unified-model parameter xi must be in [0, 1], got {xi}')
    return xi


def check_rim_imaged(cO: np.ndarray, R: float, xi: float) -> None:
    """
    Raise :class:`FeatureError` unless the whole dome is imaged as a bounded ellipse.

    Every point of the dome must satisfy ``p_sz + ξ > 0`` (the unified model's
    domain); the dome's points lie within ``asin r`` of the apex ``o_s``.
    """
    r, os_ = dome_parameters(cO, R)
    xi = _check_xi(xi)
    reach = np.arccos(np.clip(os_[2], -1.0, 1.0)) + np.arcsin(r)
    if reach >= np.arccos(-xi) - 1e-9:
        raise FeatureError('the sphere image is not a bounded ellipse for this camera '
                           f'(xi={xi}): part of the dome leaves the field of view')


# --------------------------------------------------------------------------- conics
def sphere_image_conic(cO: np.ndarray, R: float, xi: float = 0.0) -> np.ndarray:
    """
    Coefficients ``(e0…e5)`` of the sphere's image ellipse, unified model (thesis 2.55).

    ``e0 x² + e1 y² + 2e2 xy + 2e3 x + 2e4 y + e5 = 0`` with ``H = K_O + ξO_z``;
    ξ = 0 gives the perspective ellipse (2.41) up to a common factor.
    """
    cO, R = _as_sphere((cO, R))
    xi = _check_xi(xi)
    Ox, Oy, Oz = cO
    K = np.sqrt(cO @ cO - R * R)
    H = K + xi * Oz
    q = xi * xi - 1.0
    return np.array([H * H + q * Ox * Ox,
                     H * H + q * Oy * Oy,
                     q * Ox * Oy,
                     Ox * (q * Oz - xi * H),
                     Oy * (q * Oz - xi * H),
                     H * H + q * Oz * Oz - 2.0 * xi * Oz * H])


def ellipse_moments_from_conic(e: np.ndarray) -> np.ndarray:
    """
    Moments ``μ = (g_x, g_y, n20, n11, n02)`` of the region bounded by a conic ellipse.

    Centre ``g = −E⁻¹(e3, e4)``; the region is ``(p−g)ᵀ(E/k)(p−g) ≤ 1`` with
    ``k = gᵀEg − e5``, whose normalised centred moments are ``[4n20 4n11; 4n11
    4n02] = k E⁻¹`` (uniform ellipse: ``μ_ij/m00 = (Q⁻¹)_ij / 4``).
    """
    e = np.asarray(e, dtype=float).reshape(-1)
    if e.shape != (6,) or not np.isfinite(e).all():
        raise FeatureError(f'a conic needs 6 finite coefficients, got {e!r}')
    E = np.array([[e[0], e[2]], [e[2], e[1]]])
    det = np.linalg.det(E)
    scale = max(np.abs(E).max(), 1e-300)
    if det <= 1e-14 * scale * scale:
        raise FeatureError('the conic is not an ellipse (det of its quadratic part <= 0)')
    g = -np.linalg.solve(E, e[3:5])
    k = g @ E @ g - e[5]
    Q4 = k * np.linalg.inv(E)
    if Q4[0, 0] <= 0 or np.linalg.det(Q4) <= 0:
        raise FeatureError('the conic is empty or imaginary (no real ellipse)')
    return np.array([g[0], g[1], Q4[0, 0] / 4.0, Q4[0, 1] / 4.0, Q4[1, 1] / 4.0])


def sphere_ellipse_moments(cO: np.ndarray, R: float, xi: float = 0.0) -> np.ndarray:
    """
    ``μ = (g_x, g_y, n20, n11, n02)`` of the sphere's image, closed form (thesis C.14, C.1).

    ``H1 = O_z + ξK_O``, ``H2 = H1² + (ξ²−1)R²``; ``g = (O_x, O_y) H1/H2``,
    ``4n20 = (H2 − (ξ²−1)O_x²)R²/H2²``, ``4n11 = −(ξ²−1)O_xO_yR²/H2²``,
    ``4n02 = (H2 − (ξ²−1)O_y²)R²/H2²`` — with the digest's fixes (the text
    prints H2² in the 4n20/4n02 numerators, and O_xO_z in C.1's 4n11).
    """
    cO, R = _as_sphere((cO, R))
    xi = _check_xi(xi)
    check_rim_imaged(cO, R, xi)
    Ox, Oy, Oz = cO
    q = xi * xi - 1.0
    H1 = Oz + xi * np.sqrt(cO @ cO - R * R)
    H2 = H1 * H1 + q * R * R
    R2 = R * R / (H2 * H2)
    return np.array([Ox * H1 / H2, Oy * H1 / H2,
                     (H2 - q * Ox * Ox) * R2 / 4.0,
                     -q * Ox * Oy * R2 / 4.0,
                     (H2 - q * Oy * Oy) * R2 / 4.0])


def _as_moments(mu) -> np.ndarray:
    mu = np.asarray(mu, dtype=float).reshape(-1)
    if mu.shape != (5,) or not np.isfinite(mu).all():
        raise FeatureError(f'ellipse moments must be 5 finite numbers (gx, gy, n20, n11, n02), '
                           f'got {mu!r}')
    if mu[2] <= 0 or mu[4] <= 0 or mu[2] * mu[4] - mu[3] ** 2 <= 0:
        raise FeatureError(f'ellipse moments are not those of an ellipse: {mu!r}')
    return mu


def sphere_centre_from_ellipse_moments(mu, xi: float = 0.0) -> np.ndarray:
    """
    ``s_n1 = o_s/r = cO/R`` from the image ellipse's moments, any ξ ∈ [0, 1] (thesis 2.56–2.58).

    ``f(μ) = (4n20g_y² + 4n02g_x² − 8n11g_xg_y)/(g_x²+g_y²)`` (its limit at
    g = 0 is 4n20), ``h2 = 1/f``, ``h1 = √(h2 + 1 − ξ²)``; ``(s_x, s_y) = g h2/h1``.
    ``s_z`` is the root of (C.22) kept in (2.58), written in the conjugate form
    ``(h1² − ξ²(ρ²−1)) / (h1 + ξ√(h1² + (1−ξ²)(ρ²−1)))`` (ρ² = s_x² + s_y²),
    which is algebraically equal to (2.58) for ξ ≠ 1, reduces to the
    paracatadioptric (2.57) at ξ = 1, and stays accurate near ξ = 1.
    """
    gx, gy, n20, n11, n02 = _as_moments(mu)
    xi = _check_xi(xi)
    gn = float(np.hypot(gx, gy))
    if gn > 0.0:
        c, s = gx / gn, gy / gn
        f = 4.0 * (n20 * s * s + n02 * c * c - 2.0 * n11 * c * s)
    else:
        f = 2.0 * (n20 + n02)
    if not f > 0:
        raise FeatureError(f'f(μ) = {f} <= 0: the moments are not those of a sphere image')
    h2 = 1.0 / f
    h1_2 = h2 + 1.0 - xi * xi
    h1 = np.sqrt(h1_2)
    sx, sy = gx * h2 / h1, gy * h2 / h1
    rho2m1 = sx * sx + sy * sy - 1.0
    rad = h1_2 + (1.0 - xi * xi) * rho2m1
    if rad < 0:
        raise FeatureError('the moments are inconsistent with a sphere image for this xi')
    sz = (h1_2 - xi * xi * rho2m1) / (h1 + xi * np.sqrt(rad))
    s = np.array([sx, sy, sz])
    if s @ s <= 1.0:
        raise SingularConfiguration('reconstructed ‖O‖/R <= 1: the sphere contains the camera')
    return s


# --------------------------------------------------------------------------- ellipse-moment L
@dataclass(frozen=True)
class EllipseMomentEstimates:
    """What the ellipse-moment matrices need: the moments μ and the rim-plane ``n`` (n·P = 1)."""

    mu: np.ndarray
    n: np.ndarray

    def __post_init__(self):
        mu = np.asarray(self.mu, dtype=float).reshape(-1)
        n = np.asarray(self.n, dtype=float).reshape(-1)
        finite = np.isfinite(mu).all() and np.isfinite(n).all()
        if mu.shape != (5,) or n.shape != (3,) or not finite:
            raise FeatureError('EllipseMomentEstimates needs finite mu (5,) and n (3,)')
        object.__setattr__(self, 'mu', mu)
        object.__setattr__(self, 'n', n)

    @classmethod
    def for_sphere(cls, mu, R_hat: float) -> 'EllipseMomentEstimates':
        """Perspective sphere: ``Ô = R̂ s_n1(μ)`` (2.56–2.58, ξ = 0), ``n = Ô/(‖Ô‖² − R̂²)``."""
        if not (np.isfinite(R_hat) and R_hat > 0):
            raise FeatureError(f'R_hat must be finite and > 0, got {R_hat}')
        O_hat = R_hat * sphere_centre_from_ellipse_moments(mu, 0.0)
        return cls(mu, limb_plane(O_hat, R_hat))


def ellipse_moments_interaction_matrix(mu, n) -> np.ndarray:
    """
    Rows for ``(g_x, g_y, 4n20, 4n11, 4n02)`` of an ellipse with its 3D contour on ``n·P = 1``.

    Thesis 2.43 and 2.110 (the 2.43 text is garbled; this is the form the
    digest reconstructed and verified, with A4 = 4n20 in the v_z term of
    L_4n20), perspective camera; ``1/G_z = n_x g_x + n_y g_y + n_z``.
    """
    gx, gy, n20, n11, n02 = np.asarray(mu, dtype=float).reshape(5)
    nx, ny, nz = np.asarray(n, dtype=float).reshape(3)
    A, B, C = 4.0 * n20, 4.0 * n11, 4.0 * n02
    iG = nx * gx + ny * gy + nz
    L = np.empty((5, 6))
    L[0] = [-iG, 0.0, gx * iG + nx * A + ny * B, gx * gy + B, -1.0 - gx * gx - A, gy]
    L[1] = [0.0, -iG, gy * iG + nx * B + ny * C, 1.0 + gy * gy + C, -gx * gy - B, -gx]
    L[2] = [-2.0 * (nx * A + ny * B), 0.0, 2.0 * ((iG + nx * gx) * A + ny * gx * B),
            2.0 * (gy * A + gx * B), -4.0 * gx * A, 2.0 * B]
    L[3] = [-nx * B - ny * C, -nx * A - ny * B, nx * gy * A + (3.0 * iG - nz) * B + ny * gx * C,
            3.0 * gy * B + gx * C, -gy * A - 3.0 * gx * B, C - A]
    L[4] = [0.0, -2.0 * (nx * B + ny * C), 2.0 * ((iG + ny * gy) * C + nx * gy * B),
            4.0 * gy * C, -2.0 * (gy * B + gx * C), -2.0 * B]
    return L


# --------------------------------------------------------------------------- families
class SphereEllipseMoments(Feature):
    """Chaumette's ``s1 = (g_x, g_y, 2(n20 + n02))`` of the perspective ellipse (2.42–2.43)."""

    name = 'sphere_s1'
    cameras = frozenset({'perspective'})

    def labels(self) -> tuple[str, ...]:
        return ('gx', 'gy', 'a2')

    @staticmethod
    def from_ellipse_moments(mu) -> np.ndarray:
        """``s1`` from measured metric moments ``(g_x, g_y, n20, n11, n02)``."""
        gx, gy, n20, _, n02 = _as_moments(mu)
        return np.array([gx, gy, 2.0 * (n20 + n02)])

    def from_geometry(self, geometry) -> np.ndarray:
        """``s1`` from the sphere in the camera frame (2.42 via the closed-form moments)."""
        cO, R = _as_sphere(geometry)
        return self.from_ellipse_moments(sphere_ellipse_moments(cO, R, 0.0))

    def interaction_matrix(self, s, estimates: EllipseMomentEstimates) -> np.ndarray:
        """Thesis 2.43: ``[L_gx; L_gy; (L_4n20 + L_4n02)/2]``; g is taken from ``s``."""
        s = np.asarray(s, dtype=float).reshape(-1)
        if s.shape != (3,):
            raise FeatureError(f'sphere s1 has 3 components, got shape {s.shape}')
        if not isinstance(estimates, EllipseMomentEstimates):
            raise FeatureError('sphere s1 needs EllipseMomentEstimates (mu, n)')
        mu = estimates.mu.copy()
        mu[:2] = s[:2]
        L5 = ellipse_moments_interaction_matrix(mu, estimates.n)
        return np.vstack([L5[0], L5[1], 0.5 * (L5[2] + L5[4])])


def _check_radius(R_hat) -> float:
    R_hat = float(R_hat)
    if not (np.isfinite(R_hat) and R_hat > 0):
        raise FeatureError(f'the radius estimate must be finite and > 0, got {R_hat}')
    return R_hat


class SphereDome(Feature):
    """Cowan's ``s2 = (r, o_s)``, ``r = R/‖O‖``, ``o_s = O/‖O‖`` (thesis 2.51; 4 values)."""

    name = 'sphere_dome'
    cameras = ALL_CAMERAS

    def labels(self) -> tuple[str, ...]:
        return ('r', 'osx', 'osy', 'osz')

    def from_geometry(self, geometry) -> np.ndarray:
        """``(r, o_s)`` from the sphere in the camera frame."""
        r, os_ = dome_parameters(*_as_sphere(geometry))
        return np.concatenate([[r], os_])

    @staticmethod
    def from_sphere_centre(s_n1) -> np.ndarray:
        """``(r, o_s)`` from ``s_n1 = o_s/r`` (thesis Remark 2.1: ‖o_s‖ = 1)."""
        s_n1 = _as_centre(s_n1)
        d = np.linalg.norm(s_n1)
        return np.concatenate([[1.0 / d], s_n1 / d])

    def interaction_matrix(self, s, R_hat) -> np.ndarray:
        """Thesis 2.51: ``[[(r²/R) o_sᵀ, 0], [−(r/R)(I − o_s o_sᵀ), [o_s]×]]``."""
        s = np.asarray(s, dtype=float).reshape(-1)
        if s.shape != (4,) or not np.isfinite(s).all():
            raise FeatureError(f'sphere dome feature has 4 finite components, got {s!r}')
        R = _check_radius(R_hat)
        r, os_ = s[0], s[1:]
        L = np.zeros((4, 6))
        L[0, :3] = r * r / R * os_
        L[1:, :3] = -(r / R) * (np.eye(3) - np.outer(os_, os_))
        L[1:, 3:] = skew(os_)
        return L


def _as_centre(s) -> np.ndarray:
    s = np.asarray(s, dtype=float).reshape(-1)
    if s.shape != (3,) or not np.isfinite(s).all():
        raise FeatureError(f's_n1 must be a finite 3-vector, got {s!r}')
    if s @ s <= 1.0:
        raise SingularConfiguration('‖s_n1‖ = ‖O‖/R <= 1: the sphere contains the camera')
    return s


def sphere_centre_interaction_matrix(s_n1, R_hat) -> np.ndarray:
    """``L = [−I3/R̂, [s_n1]×]`` (thesis 2.52, 2.107)."""
    s = _as_centre(s_n1)
    R = _check_radius(R_hat)
    return np.hstack([-np.eye(3) / R, skew(s)])


class SphereCentre(Feature):
    """``s_n1 = o_s/r = cO/R`` (thesis 2.52): the centre's point matrix scaled by 1/R."""

    name = 'sphere_centre'
    cameras = ALL_CAMERAS

    def labels(self) -> tuple[str, ...]:
        return ('Ox/R', 'Oy/R', 'Oz/R')

    def from_geometry(self, geometry) -> np.ndarray:
        """``cO/R`` from the sphere in the camera frame."""
        cO, R = _as_sphere(geometry)
        return cO / R

    @staticmethod
    def from_ellipse_moments(mu, xi: float = 0.0) -> np.ndarray:
        """From the image ellipse's metric moments, unified model ξ (2.56–2.58)."""
        return sphere_centre_from_ellipse_moments(mu, xi)

    @staticmethod
    def from_spherical_moments(moments) -> np.ndarray:
        """From the dome's spherical moments of order ≤ 1 (thesis 2.105; any central camera)."""
        return sphere_centre_from_centroid(centroid(moments))

    def interaction_matrix(self, s, R_hat) -> np.ndarray:
        """Thesis 2.52 with the estimate ``R̂`` (e.g. the constant ``k R``)."""
        return sphere_centre_interaction_matrix(s, R_hat)


class SphereCylindrical(Feature):
    """``s_n2 = (ρ, θ, o_sz/r)``: cylindrical coordinates of ``s_n1`` (thesis 2.53, 2.59)."""

    name = 'sphere_cylindrical'
    cameras = ALL_CAMERAS

    def labels(self) -> tuple[str, ...]:
        return ('rho', 'theta', 'Oz/R')

    def angular(self) -> np.ndarray:
        return np.array([False, True, False])

    @staticmethod
    def from_sphere_centre(s_n1) -> np.ndarray:
        """``(ρ, θ, s_z)`` with ``θ = atan2(s_y, s_x)``; ρ ≈ 0 raises SingularConfiguration."""
        s = _as_centre(s_n1)
        rho = float(np.hypot(s[0], s[1]))
        if rho < MIN_RHO:
            raise SingularConfiguration('rho = 0: the sphere centre is on the optical axis '
                                        '(dead zone), theta is undefined')
        return np.array([rho, np.arctan2(s[1], s[0]), s[2]])

    def from_geometry(self, geometry) -> np.ndarray:
        """``s_n2`` from the sphere in the camera frame."""
        cO, R = _as_sphere(geometry)
        return self.from_sphere_centre(cO / R)

    def from_ellipse_moments(self, mu, xi: float = 0.0) -> np.ndarray:
        """From the image ellipse's moments (2.56–2.59); θ = atan2(g_y, g_x)."""
        return self.from_sphere_centre(sphere_centre_from_ellipse_moments(mu, xi))

    def interaction_matrix(self, s, R_hat) -> np.ndarray:
        """Thesis 2.53 (= ``n2M_n1 L_sn1``)."""
        s = np.asarray(s, dtype=float).reshape(-1)
        if s.shape != (3,) or not np.isfinite(s).all():
            raise FeatureError(f'sphere s_n2 has 3 finite components, got {s!r}')
        R = _check_radius(R_hat)
        rho, th, sz = s
        if rho < MIN_RHO:
            raise SingularConfiguration('rho = 0: L_sn2 is singular (det n2M_n1 = 1/rho)')
        c, sn = np.cos(th), np.sin(th)
        return np.array([
            [-c / R, -sn / R, 0.0, sn * sz, -c * sz, 0.0],
            [sn / (rho * R), -c / (rho * R), 0.0, c * sz / rho, sn * sz / rho, -1.0],
            [0.0, 0.0, -1.0 / R, -rho * sn, rho * c, 0.0]])


# --------------------------------------------------------------------------- Theorem 3.2
def theorem_3_2_matrix(s_n1, R: float, R_hat: float) -> np.ndarray:
    """``L_sn1(R) L̂_sn1(R̂)⁺``, the closed-loop matrix of thesis C.26–C.29."""
    L = sphere_centre_interaction_matrix(s_n1, R)
    return L @ np.linalg.pinv(sphere_centre_interaction_matrix(s_n1, R_hat))


def theorem_3_2_eigenvalues(s_n1, R: float, R_hat: float) -> np.ndarray:
    """
    Eigenvalues of ``L L̂⁺`` for the sphere (thesis Theorem 3.2, C.30), ascending order list.

    ``R̂/R`` (along s_n1) and ``R̂(r² + R R̂)/(R(r² + R̂²))`` (double), with
    ``r = 1/‖s_n1‖``; all positive iff ``R̂ > 0``.
    """
    s = _as_centre(s_n1)
    R, R_hat = _check_radius(R), _check_radius(R_hat)
    r2 = 1.0 / (s @ s)
    lam2 = R_hat * (r2 + R * R_hat) / (R * (r2 + R_hat * R_hat))
    return np.sort(np.array([R_hat / R, lam2, lam2]))
