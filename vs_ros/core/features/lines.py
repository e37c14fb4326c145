"""
Line features (thesis §2.2, App. B).

A 3D line ``D`` is the intersection of its *interpretation plane*
``n1·P = 0`` (through the projection centre) with an orthogonal plane
``n2·P + d2 = 0`` (thesis 2.23); the image of ``D`` on the unit sphere is the
great circle of normal ``n1`` (2.32) and every feature here is a 2-parameter
chart of ``n1``.  ``n1`` moves as ``ṅ1 = −(n2/d2)(n1·v) + n1 × ω``, i.e.
``L_n1 = [−(1/d2) n2 n1ᵀ, [n1]×]`` (2.27 as corrected in digest §3.2; the text
prints ``n1 n1ᵀ``).  Only ``n2/d2 = −c/‖c‖²`` enters, ``c`` being the foot of
the perpendicular from the centre to ``D``.

**Normal-sign convention.**  ``n1`` is *oriented*: for a line given by two
points ``(P_a, P_b)`` (3D, on the sphere, or in the image) ``n1 =
normalise(P_a × P_b)``, so it follows the order of the points (the image
gradient direction plays this role for an edge).  ``θ = atan2(n1y, n1x)``
and ``(φx, φy) = (atan2(n1x, n1z), atan2(n1y, n1z))`` are then continuous
along a motion; reversing the order maps ``θ → θ + π``, ``φ → −φ``.  A conic
(the catadioptric image) carries no orientation: :func:`normal_from_moments`
takes the sign of ``n1z`` as an argument (thesis 2.38: "le signe ± peut être
fixé à partir du sens de n1").

Families (all accept perspective, unified and fish-eye images through
``n1``; estimates: the estimated 3D line as two points ``(2, 3)`` in the
camera frame):

* :class:`LineRhoTheta`: ``s1 = (ρ, θ)``, ``ρ = −n1z/√(n1x² + n1y²)`` (2.26, 2.28).
* :class:`LineK3K4`: ``s2 = (k3, k4) = (n1x/n1z, n1y/n1z)`` (2.31).
* :class:`LineSpherical`: ``s_n1 = (φ, θ)``, ``φ = arcsin n1z`` (2.33, 2.34).
* :class:`LineSphericalCartesian`: ``s_n2 = (φx, φy)`` (2.35, 2.36).
"""

from __future__ import annotations

import numpy as np

from .base import Feature, FeatureError, SingularConfiguration
from .points import as_points, as_unit_vectors, chart_inverse_cartesian, SINGULAR_TOLERANCE
from ..geometry.vectors import cross


def line_planes(P: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """
    ``(n1, n2, d2)`` of thesis 2.23 for the line through ``P[0]``, ``P[1]`` (camera frame).

    ``n1 = normalise(P0 × P1)`` (oriented by the point order), ``n2 = −c/‖c‖``,
    ``d2 = ‖c‖ > 0`` with ``c`` the point of the line closest to the centre.
    Raises :class:`SingularConfiguration` for a line through the centre (``d2 = 0``).
    """
    P = as_points(P, 2)
    u = P[1] - P[0]
    lu = float(np.linalg.norm(u))
    if lu < SINGULAR_TOLERANCE:
        raise FeatureError('the two points defining the line coincide')
    u = u / lu
    c = P[0] - u * float(P[0] @ u)
    d2 = float(np.linalg.norm(c))
    n = cross(P[0], P[1])
    nn = float(np.linalg.norm(n))
    if d2 < SINGULAR_TOLERANCE or nn < SINGULAR_TOLERANCE * lu:
        raise SingularConfiguration('the line passes through the projection centre (d2 = 0)')
    return n / nn, -c / d2, d2


def normal_from_sphere(ps: np.ndarray) -> np.ndarray:
    """``n1 = normalise(p_as × p_bs)`` from two unit vectors ``(2, 3)`` on the great circle."""
    ps = as_unit_vectors(ps, 2)
    n = cross(ps[0], ps[1])
    nn = float(np.linalg.norm(n))
    if nn < SINGULAR_TOLERANCE:
        raise SingularConfiguration('the two line points have (anti)parallel rays: n1 undefined')
    return n / nn


def line_conic(n1: np.ndarray, xi: float) -> np.ndarray:
    """
    ``(e0, …, e5)`` of the unified-model image of a line (thesis 2.29 / B.7).

    ``e0 x² + e1 y² + 2e2 xy + 2e3 x + 2e4 y + e5 = 0``; an ellipse iff
    ``ξ² − n1x² − n1y² > 0``, the line ``n1·(x, y, 1) = 0`` when ``ξ = 0``.
    """
    nx, ny, nz = np.asarray(n1, dtype=float)
    x2 = xi * xi
    return np.array([nz * nz * x2 + (x2 - 1) * nx * nx, nz * nz * x2 + (x2 - 1) * ny * ny,
                     (x2 - 1) * nx * ny, -nx * nz, -ny * nz, -nz * nz])


def normal_from_moments(mu, xi: float, n1z_sign: float = 1.0) -> np.ndarray:
    """
    ``n1`` from the moments ``μ = (g_x, g_y, n20, n11, n02)`` of the line's full ellipse.

    Thesis 2.38–2.39 / B.13–B.18 with the digest §3.2 fix (``−8 n11``):
    ``α_ξ = (g_x² + g_y²)/(4n20 g_y² + 4n02 g_x² − 8n11 g_x g_y)`` (``1/(4n20)``
    at ``g = 0``), ``|n1z| = √(α_ξ + 1 − ξ²)``, ``(n1x, n1y) = α_ξ g/n1z``.
    ``n1z_sign`` chooses the orientation (the conic does not carry it).
    """
    mu = np.asarray(mu, dtype=float)
    if mu.shape != (5,) or not np.isfinite(mu).all():
        raise FeatureError(f'expected finite moments (gx, gy, n20, n11, n02), got {mu}')
    if n1z_sign == 0 or not np.isfinite(n1z_sign):
        raise FeatureError('n1z_sign must be a non-zero number')
    gx, gy, n20, n11, n02 = mu
    g2 = gx * gx + gy * gy
    den = 4 * n20 * gy * gy + 4 * n02 * gx * gx - 8 * n11 * gx * gy
    if g2 < 1e-14:
        if n20 <= 0:
            raise FeatureError('moments do not describe an ellipse (n20 <= 0)')
        alpha = 1.0 / (4.0 * n20)
    else:
        if den <= 0:
            raise FeatureError('moments do not describe an ellipse (alpha_xi <= 0)')
        alpha = g2 / den
    nz2 = alpha + 1.0 - xi * xi
    if nz2 <= 0:
        raise FeatureError('moments inconsistent with xi (alpha_xi + 1 - xi^2 <= 0)')
    nz = np.copysign(np.sqrt(nz2), n1z_sign)
    n = np.array([alpha * gx / nz, alpha * gy / nz, nz])
    return n / np.linalg.norm(n)


class _LineFeature(Feature):
    """Shared machinery: every line family is a chart of the oriented normal ``n1``."""

    cameras = frozenset({'perspective', 'unified', 'fisheye'})
    stems: tuple[str, str] = ('', '')

    def labels(self) -> tuple[str, ...]:
        """Return the two chart coordinates."""
        return self.stems

    def _check_s(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if s.shape != (2,) or not np.isfinite(s).all():
            raise FeatureError(f'{self.name}: expected finite s of shape (2,), got {s.shape}')
        return s

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """``s`` from two points ``(2, 3)`` of the line in the camera frame."""
        return self.from_normal(line_planes(P)[0])

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """``s`` from two unit vectors ``(2, 3)`` of the line's spherical image."""
        return self.from_normal(normal_from_sphere(ps))

    def from_image(self, m: np.ndarray, camera) -> np.ndarray:
        """``s`` from two metric image points ``(2, 2)`` of the line lifted by ``camera``."""
        m = np.asarray(m, dtype=float)
        if m.shape != (2, 2) or not np.isfinite(m).all():
            raise FeatureError(f'expected finite (2, 2) image points, got shape {m.shape}')
        if camera.name not in self.cameras:
            raise FeatureError(f'{self.name} does not support camera model {camera.name!r}')
        return self.from_sphere(camera.lift_metric(m))

    def from_moments(self, mu, xi: float, n1z_sign: float = 1.0) -> np.ndarray:
        """``s`` from the moments of the catadioptric ellipse (thesis 2.38–2.39, fixed)."""
        return self.from_normal(normal_from_moments(mu, xi, n1z_sign))

    def from_normal(self, n1: np.ndarray) -> np.ndarray:
        """``s`` from the unit normal ``n1`` of the interpretation plane."""
        raise NotImplementedError

    def to_normal(self, s: np.ndarray) -> np.ndarray:
        """Return the unit normal ``n1`` back from ``s``."""
        raise NotImplementedError

    def _rows(self, n1: np.ndarray, w: np.ndarray, s: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def interaction_matrix(self, s: np.ndarray, line: np.ndarray) -> np.ndarray:
        """
        ``L_s`` at ``s`` for the estimated 3D line (two points ``(2, 3)``, camera frame).

        ``n1`` comes from ``s``; the line estimate only supplies ``n2/d2``.
        """
        s = self._check_s(s)
        _, n2, d2 = line_planes(line)
        return self._rows(self.to_normal(s), n2 / d2, s)


def _check_theta_chart(n1: np.ndarray) -> float:
    r = float(np.hypot(n1[0], n1[1]))
    if r < SINGULAR_TOLERANCE:
        raise SingularConfiguration('line chart undefined for n1x = n1y = 0 '
                                    '(line in a plane parallel to the image)')
    return r


class LineRhoTheta(_LineFeature):
    """
    ``s1 = (ρ, θ)``, ``ρ = −n1z/√(n1x² + n1y²)``, ``θ = atan2(n1y, n1x)`` (thesis 2.26).

    The polar line of the image centre (the perspective image line
    ``x cos θ + y sin θ = ρ``); singular for ``n1x = n1y = 0``.
    """

    name = 'line_rho_theta'
    stems = ('rho', 'theta')

    def angular(self) -> np.ndarray:
        """θ is an angle."""
        return np.array([False, True])

    def from_normal(self, n1: np.ndarray) -> np.ndarray:
        """Thesis 2.26 (atan2 form)."""
        r = _check_theta_chart(n1)
        return np.array([-n1[2] / r, np.arctan2(n1[1], n1[0])])

    def to_normal(self, s: np.ndarray) -> np.ndarray:
        """``n1 = (cos θ, sin θ, −ρ)/√(1 + ρ²)``."""
        rho, th = s
        return np.array([np.cos(th), np.sin(th), -rho]) / np.sqrt(1.0 + rho * rho)

    def _rows(self, n1, w, s):
        # thesis 2.28, λρ = (ρ n2x cθ + ρ n2y sθ + n2z)/d2, λθ = (n2x sθ − n2y cθ)/d2
        rho, th = s
        c, si = np.cos(th), np.sin(th)
        lr = rho * w[0] * c + rho * w[1] * si + w[2]
        lt = w[0] * si - w[1] * c
        return np.array([
            [lr * c, lr * si, -lr * rho, (1 + rho * rho) * si, -(1 + rho * rho) * c, 0.0],
            [lt * c, lt * si, -lt * rho, -rho * c, -rho * si, -1.0]])


class LineK3K4(_LineFeature):
    """
    ``s2 = (k3, k4) = (e3/e5, e4/e5) = (n1x/n1z, n1y/n1z)`` (thesis 2.31).

    Independent of the sign of ``n1``; for ``ξ = 1`` the centre of the image
    circle (2.30).  Singular when ``n1z = 0`` (interpretation plane orthogonal
    to the image).
    """

    name = 'line_k3k4'
    stems = ('k3', 'k4')

    def from_normal(self, n1: np.ndarray) -> np.ndarray:
        """``(n1x/n1z, n1y/n1z)``."""
        if abs(n1[2]) < SINGULAR_TOLERANCE:
            raise SingularConfiguration('(k3, k4) undefined for n1z = 0')
        return n1[:2] / n1[2]

    def to_normal(self, s: np.ndarray) -> np.ndarray:
        """``n1 ∝ (k3, k4, 1)`` (the representative with ``n1z > 0``)."""
        n = np.array([s[0], s[1], 1.0])
        return n / np.linalg.norm(n)

    def _rows(self, n1, w, s):
        # thesis 2.31, λk3 = (−n2x + k3 n2z)/d2, λk4 = (−n2y + k4 n2z)/d2
        k3, k4 = s
        l3 = -w[0] + k3 * w[2]
        l4 = -w[1] + k4 * w[2]
        return np.array([[k3 * l3, k4 * l3, l3, k3 * k4, -(1 + k3 * k3), k4],
                         [k3 * l4, k4 * l4, l4, 1 + k4 * k4, -k3 * k4, -k3]])


class LineSpherical(_LineFeature):
    """
    ``s_n1 = (φ, θ)``, ``φ = arcsin n1z``, ``θ = atan2(n1y, n1x)`` (thesis 2.33).

    ``ρ = −tan φ`` links it to :class:`LineRhoTheta`; singular only for
    ``n1x = n1y = 0``, which a sensor with a central dead zone never sees.
    """

    name = 'line_spherical'
    stems = ('phi', 'theta')

    def angular(self) -> np.ndarray:
        """Both components are angles."""
        return np.array([True, True])

    def from_normal(self, n1: np.ndarray) -> np.ndarray:
        """Thesis 2.33, ``φ = atan2(n1z, √(n1x² + n1y²))``."""
        r = _check_theta_chart(n1)
        return np.array([np.arctan2(n1[2], r), np.arctan2(n1[1], n1[0])])

    def to_normal(self, s: np.ndarray) -> np.ndarray:
        """``n1 = (cφ cθ, cφ sθ, sφ)``."""
        phi, th = s
        return np.array([np.cos(phi) * np.cos(th), np.cos(phi) * np.sin(th), np.sin(phi)])

    def _rows(self, n1, w, s):
        # thesis 2.34, λ2 = −n2z/d2, λθ = (n2x sθ − n2y cθ)/d2
        phi, th = s
        cp = np.cos(phi)
        if abs(cp) < SINGULAR_TOLERANCE:
            raise SingularConfiguration('L of (phi, theta) singular at cos phi = 0')
        tp = np.tan(phi)
        c, si = np.cos(th), np.sin(th)
        l2 = -w[2]
        lt = w[0] * si - w[1] * c
        return np.array([[l2 * c, l2 * si, l2 * tp, -si, c, 0.0],
                         [lt * c, lt * si, lt * tp, c * tp, si * tp, -1.0]])


class LineSphericalCartesian(_LineFeature):
    """
    ``s_n2 = (φx, φy) = (atan2(n1x, n1z), atan2(n1y, n1z))`` (thesis 2.35, atan2 form).

    Equal to ``(arctan k3, arctan k4)`` for ``n1z > 0``; with the oriented
    normal the chart is continuous except at ``n1x = n1z = 0`` and
    ``n1y = n1z = 0`` (thesis §2.2.2), but it cannot be inverted on
    ``n1z = 0`` (both angles ±π/2), reported as :class:`SingularConfiguration`.
    """

    name = 'line_spherical_cartesian'
    stems = ('phix', 'phiy')

    def angular(self) -> np.ndarray:
        """Both components are angles."""
        return np.array([True, True])

    def from_normal(self, n1: np.ndarray) -> np.ndarray:
        """Thesis 2.35 (atan2 form)."""
        if np.hypot(n1[0], n1[2]) < SINGULAR_TOLERANCE or \
                np.hypot(n1[1], n1[2]) < SINGULAR_TOLERANCE:
            raise SingularConfiguration('(phix, phiy) undefined at n1x = n1z = 0 or n1y = n1z = 0')
        return np.array([np.arctan2(n1[0], n1[2]), np.arctan2(n1[1], n1[2])])

    def to_normal(self, s: np.ndarray) -> np.ndarray:
        """Inverse chart (``n1z = 0`` is not invertible)."""
        return chart_inverse_cartesian(s[None, :])[0]

    def _rows(self, n1, w, s):
        # thesis 2.36 with c²φx = n1z²/a, tφx = n1x/n1z, a = n1x² + n1z² (same for y, b),
        # λφx = (n2z tφx − n2x)/d2, written without 1/n1z:
        #   L_φx = [(n1x w_z − n1z w_x)/a · n1ᵀ | n1x n1y/a, −1, n1y n1z/a]
        #   L_φy = [(n1y w_z − n1z w_y)/b · n1ᵀ | 1, −n1x n1y/b, −n1x n1z/b]
        x, y, z = n1
        a = x * x + z * z
        b = y * y + z * z
        L = np.zeros((2, 6))
        L[0, :3] = (x * w[2] - z * w[0]) / a * n1
        L[0, 3:] = [x * y / a, -1.0, y * z / a]
        L[1, :3] = (y * w[2] - z * w[1]) / b * n1
        L[1, 3:] = [1.0, -x * y / b, -x * z / b]
        return L


def line_spherical_to_cartesian(s: np.ndarray) -> np.ndarray:
    """
    Chart change ``(φ, θ) → (φx, φy)`` of the line (thesis 2.37 as fixed in digest §3.2).

    Satisfies ``tan θ = tan φy/tan φx`` and ``1/sin²φ = 1 + tan²φx + tan²φy``.
    """
    return LineSphericalCartesian().from_normal(LineSpherical().to_normal(np.asarray(s, float)))


def line_cartesian_to_spherical(s: np.ndarray) -> np.ndarray:
    """Chart change ``(φx, φy) → (φ, θ)`` of the line (inverse of the above)."""
    return LineSpherical().from_normal(
        LineSphericalCartesian().to_normal(np.asarray(s, float)))
