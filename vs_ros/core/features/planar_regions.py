"""
Six-DOF spherical-moment features of a planar region (thesis §2.4; digest §3.4).

A camera rotation moves the spherical image of a region rigidly, so every
rotation invariant of its moments has an interaction matrix ``[L_v 0]``
(thesis Table 2.3), and a translation changes the image's shape only through
perspective.  :class:`PlanarRegionSphericalMoments` pairs three rotation
invariants, which fix the translation, with three rotation-covariant
features, which then fix the rotation:

* ``a_s = 1/√m000`` — the region's size (solid angle), ≈ distance / √area;
* ``r2 = tr(μ²)/(tr μ)²`` — the elongation of the centred inertia ``μ``
  (thesis §2.4.3 relations), a second-order scale invariant;
* ``r3 = ‖T‖²/m000⁵`` — ``T`` the centred third-order moment tensor, a
  third-order scale invariant: it sees the perspective skew of a
  non-symmetric region, which a second-order feature misses when the region
  faces the camera;
* ``g_x, g_y`` — the centroid ``g_d`` (2.62; rows 2.82–2.84) and ``φ_z``,
  the orientation about the optical axis (2.97, 2.100; an angle).

``L`` is the chain rule on the moment rows (2.71) with the region's plane
``n·P = 1`` (``n = a`` for a planar object, digest §3.4), so moments up to
order 5 are needed (``r3`` uses order 3).  Only a region with no symmetry
makes all six observable: ``T = 0`` for a centrally symmetric one and ``φ_z``
is undefined for isotropic second moments.

The spherical moments of a planar 3D polygon (for simulation and tests) are
integrated in its plane, ``ds = |h| dA/‖P‖³`` (``h`` the plane's distance).
"""

from __future__ import annotations

import numpy as np

from .base import Feature, FeatureError, SingularConfiguration
from .image_moments import plane_parameters, polygon_quadrature
from .moments import (_ANGLE_INDEX, _exponents, centroid, centroid_interaction_matrix, Moments,
                      moments_interaction_array, power_sum_array, REGION)
from ..geometry.vectors import cross

#: the moment order the features need (the rows of order-3 moments need order 5)
MOMENT_ORDER = 5


def polygon_in_plane(cP) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Return ``(origin, e1, e2, uv)``: an in-plane frame of a 3D polygon and its 2D vertices."""
    cP = np.asarray(cP, dtype=float)
    if cP.ndim != 2 or cP.shape[1] != 3 or cP.shape[0] < 3 or not np.isfinite(cP).all():
        raise FeatureError(f'a polygon needs >= 3 finite 3D vertices, got shape {cP.shape}')
    o = cP.mean(axis=0)
    d = cP - o
    # Newell's normal Σ d_i × d_{i+1} (robust for non-convex polygons), as np.cross computes
    # it row by row (C order, so that the sum rounds as before)
    dn = np.concatenate([d[1:], d[:1]])
    cr = np.empty_like(d)
    np.subtract(d[:, [1, 2, 0]] * dn[:, [2, 0, 1]], d[:, [2, 0, 1]] * dn[:, [1, 2, 0]], out=cr)
    nrm = cr.sum(axis=0)
    dmax = float(np.abs(d).max())
    nn = np.linalg.norm(nrm)
    if not nn > 1e-12 * max(1.0, dmax) ** 2:
        raise FeatureError('the polygon has zero area')
    nrm /= nn
    if np.abs(d @ nrm).max() > 1e-9 * max(1.0, dmax):
        raise FeatureError('the polygon is not planar')
    e1 = d[int(np.argmax(np.linalg.norm(d, axis=1)))]
    e1 = e1 - (e1 @ nrm) * nrm
    e1 /= np.linalg.norm(e1)
    (n0, n1, n2), (a0, a1, a2) = nrm.tolist(), e1.tolist()
    e2 = np.array([n1 * a2 - n2 * a1, n2 * a0 - n0 * a2, n0 * a1 - n1 * a0])    # nrm × e1
    return o, e1, e2, np.stack([d @ e1, d @ e2], axis=1)


def polygon_plane(cP) -> np.ndarray:
    """``n`` with ``n·P = 1`` of a planar polygon's plane (camera frame; digest §3.4)."""
    return plane_parameters(np.asarray(cP, dtype=float))


def polygon_spherical_moments(cP, order: int = MOMENT_ORDER, n: int = 16) -> Moments:
    """
    Spherical moments (thesis 2.61) of a planar 3D polygon's image, by in-plane quadrature.

    ``ds = |h| dA/‖P‖³``, ``h`` the distance of the polygon's plane to the
    camera centre; the polygon must lie in front of that plane's horizon,
    which holds whenever ``h > 0`` (the camera is not in the plane).  The
    quadrature's signed weights (a non-convex polygon's fan) are summed in
    one pass (:func:`~.moments.power_sum_array`).
    """
    o, e1, e2, uv = polygon_in_plane(cP)
    h = abs(float(cross(e1, e2) @ o))
    if not h > 1e-9:
        raise SingularConfiguration("the camera is in the polygon's plane")
    pts, w = polygon_quadrature(uv, n)
    # the nodes and weights as computed before issue 18 (bit for bit): only the sums differ
    P = o + pts[:, :1] * e1 + pts[:, 1:] * e2
    r = np.linalg.norm(P, axis=1)
    D = power_sum_array(P / r[:, None], w * h / r ** 3, order).ravel().tolist()
    o1 = order + 1
    return {e: D[(e[0] * o1 + e[1]) * o1 + e[2]] for e in _exponents(order)}


class RigidPolygonMoments:
    """
    Spherical moments and plane of one rigid planar polygon at any camera pose (issue 18).

    :func:`polygon_spherical_moments` builds the polygon's in-plane frame and
    its quadrature for each pose; for a rigid polygon they are the same in the
    object frame at every pose, so here they are built once (``vertices_o``,
    the object-frame vertices) and a pose only moves the nodes:
    ``P = R Q + t``, ``h = |ν_c·t + ν·o|`` (``ν`` the unit normal, ``o`` a
    point of the plane).  Same sums as :func:`polygon_spherical_moments` of
    the camera-frame vertices, to rounding (``test_region_moments_vectorised``).
    """

    def __init__(self, vertices_o, n: int = 16):
        o, e1, e2, uv = polygon_in_plane(vertices_o)
        pts, w = polygon_quadrature(uv, n)
        self.nodes = o + pts[:, :1] * e1 + pts[:, 1:] * e2        # (N, 3), object frame
        self.weights = w
        (a0, a1, a2), (b0, b1, b2) = e1.tolist(), e2.tolist()
        self.normal = np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
        self.offset = float(self.normal @ o)                       # ν·X = offset on the plane

    def _distance(self, cTo: np.ndarray) -> tuple[np.ndarray, float]:
        """Return ``(ν_c, d)``: the camera-frame unit normal and ``ν_c·P = d`` on the plane."""
        nu = cTo[:3, :3] @ self.normal
        return nu, self.offset + float(nu @ cTo[:3, 3])

    def moments(self, cTo: np.ndarray, order: int = MOMENT_ORDER) -> Moments:
        """Return the spherical moments of the polygon's image at pose ``cTo`` (thesis 2.61)."""
        _, d = self._distance(cTo)
        h = abs(d)
        if not h > 1e-9:
            raise SingularConfiguration("the camera is in the polygon's plane")
        P = self.nodes @ cTo[:3, :3].T + cTo[:3, 3]
        r = np.sqrt(np.einsum('ij,ij->i', P, P))
        D = power_sum_array(P / r[:, None], self.weights * h / r ** 3, order).ravel().tolist()
        o1 = order + 1
        return {e: D[(e[0] * o1 + e[1]) * o1 + e[2]] for e in _exponents(order)}

    def plane(self, cTo: np.ndarray) -> np.ndarray:
        """Return ``n`` (``n·P = 1``) of the polygon's plane at pose ``cTo``, as polygon_plane."""
        nu, d = self._distance(cTo)
        if not abs(d) > 1e-12:
            raise SingularConfiguration("the camera is in the polygon's plane")
        return nu / d


def _raw(m: Moments, *axes: int) -> float:
    e = [0, 0, 0]
    for a in axes:
        e[a] += 1
    try:
        return m[tuple(e)]
    except KeyError:
        raise FeatureError(f'moment m{tuple(e)} is needed but missing') from None


def _tensor_index():
    """Positions in ``moment_exponents(3)`` of ``e_a + e_b`` (3, 3) and ``e_a + e_b + e_c``."""
    pos = {e: i for i, e in enumerate(_exponents(3))}
    unit = np.eye(3, dtype=int)
    i2 = np.array([[pos[tuple(unit[a] + unit[b])] for b in range(3)] for a in range(3)])
    i3 = np.array([[[pos[tuple(unit[a] + unit[b] + unit[c])] for c in range(3)]
                    for b in range(3)] for a in range(3)])
    return i2, i3


_I2, _I3 = _tensor_index()


def _moment_vector(m: Moments) -> np.ndarray:
    """Return the moments of order <= 3 in :func:`~.moments.moment_exponents` order."""
    try:
        return np.array([m[e] for e in _exponents(3)], dtype=float)
    except KeyError:
        missing = next(e for e in _exponents(3) if e not in m)
        raise FeatureError(f'moment m{missing} is needed but missing') from None


def _tensors(v: np.ndarray):
    """``(m000, m_a, M_ab, M_abc)`` of a moment vector (:func:`_moment_vector`, or rows)."""
    return v[0], v[1:4], v[_I2], v[_I3]


def _centred(m0: float, m1: np.ndarray, M2: np.ndarray):
    """``g`` (2.62), ``m1 = g m000`` and the centred inertia ``μ`` (as the loop-based code)."""
    if not m0 > 0:
        raise FeatureError(f'm000 must be > 0, got {m0}')
    g = m1 / m0
    m1 = g * m0
    return g, m1, M2 - np.outer(m1, m1) / m0


def _check_angles(mu: np.ndarray) -> None:
    """Raise as :func:`~.moments.rotation_angles` does when an orientation angle is undefined."""
    scale = 1e-14 * max(1.0, float(np.abs(mu).max()))
    for a, (num, d1, d2) in enumerate(_ANGLE_INDEX):
        if np.hypot(mu[d1] - mu[d2], 2.0 * mu[num]) < scale:
            raise SingularConfiguration(f'orientation angle {"xyz"[a]} undefined '
                                        '(isotropic second moments in that plane)')


def _third(g, m0, M2, M3) -> np.ndarray:
    """:func:`central_third_moments` from the tensors (broadcasts and transposed views)."""
    X = g[:, None, None] * M2
    return (M3 - X - X.transpose(1, 0, 2) - X.transpose(1, 2, 0)
            + 2.0 * m0 * ((g[:, None] * g)[:, :, None] * g))


def central_third_moments(m: Moments) -> np.ndarray:
    """``T_abc = m_abc − (g_a m_bc + g_b m_ac + g_c m_ab) + 2 m000 g_a g_b g_c`` (3, 3, 3)."""
    g = centroid(m)
    m0 = _raw(m)
    M2 = np.array([[_raw(m, a, b) for b in range(3)] for a in range(3)])
    M3 = np.array([[[_raw(m, a, b, c) for c in range(3)] for b in range(3)] for a in range(3)])
    X = np.einsum('a,bc->abc', g, M2)
    return (M3 - X - np.einsum('bac->abc', X) - np.einsum('cab->abc', X)
            + 2.0 * m0 * np.einsum('a,b,c->abc', g, g, g))


def central_third_moments_interaction(m: Moments, Lm: dict) -> np.ndarray:
    """``∂T_abc/∂v`` (3, 3, 3, 6) by the product rule on the raw moment rows ``Lm`` (2.71)."""
    g = centroid(m)
    m0 = _raw(m)
    dg = centroid_interaction_matrix(m, Lm)
    unit = np.eye(3, dtype=int)

    def row(*axes):
        e = sum((unit[a] for a in axes), np.zeros(3, dtype=int))
        return Lm[tuple(int(x) for x in e)]

    M2 = np.array([[_raw(m, a, b) for b in range(3)] for a in range(3)])
    dM2 = np.array([[row(a, b) for b in range(3)] for a in range(3)])
    dM3 = np.array([[[row(a, b, c) for c in range(3)] for b in range(3)] for a in range(3)])
    dX = np.einsum('aj,bc->abcj', dg, M2) + np.einsum('a,bcj->abcj', g, dM2)
    ggg = np.einsum('a,b,c->abc', g, g, g)
    dggg = np.einsum('aj,b,c->abcj', dg, g, g)
    dggg = dggg + np.einsum('bacj->abcj', dggg) + np.einsum('cabj->abcj', dggg)
    return (dM3 - dX - np.einsum('bacj->abcj', dX) - np.einsum('cabj->abcj', dX)
            + 2.0 * np.einsum('abc,j->abcj', ggg, row()) + 2.0 * m0 * dggg)


class PlanarRegionSphericalMoments(Feature):
    """
    ``s = (g_x, g_y, a_s, r2, r3, φ_z)`` of a planar region's spherical image; see the module.

    Geometry: the polygon's vertices (N, 3) in the camera frame.  Estimates
    for ``L``: ``(m, n)``, the moments up to order 5 and the plane
    ``n·P = 1``.  Any central camera (the moments come from the sphere).
    """

    name = 'planar_region_spherical_moments'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def labels(self) -> tuple[str, ...]:
        return ('g_x', 'g_y', 'a_s', 'r2', 'r3', 'phi_z')

    def angular(self) -> np.ndarray:
        return np.array([False, False, False, False, False, True])

    @staticmethod
    def from_moments(m: Moments) -> np.ndarray:
        """Return the six features from the spherical moments (order >= 3)."""
        m0, m1, M2, M3 = _tensors(_moment_vector(m))
        g, _, mu = _centred(m0, m1, M2)
        t = np.trace(mu)
        if not t > 0:
            raise SingularConfiguration('the region has no extent (tr μ = 0)')
        T = _third(g, m0, M2, M3)
        _check_angles(mu)
        phi_z = 0.5 * np.arctan2(2.0 * mu[0, 1], mu[0, 0] - mu[1, 1])
        return np.array([g[0], g[1], 1.0 / np.sqrt(m0), np.trace(mu @ mu) / t ** 2,
                         np.einsum('abc,abc->', T, T) / m0 ** 5, phi_z])

    def from_geometry(self, geometry) -> np.ndarray:
        """From the polygon's camera-frame vertices (N, 3)."""
        return self.from_moments(polygon_spherical_moments(geometry, 3))

    def interaction_matrix(self, s, estimates) -> np.ndarray:
        """
        Rows of the six features (6 × 6); ``estimates = (m, n)``, moments to order 5.

        Vectorised: the moment rows (2.71) of every exponent up to order 3 come
        from :func:`~.moments.moments_interaction_array` in one pass, and the
        chain rule runs on the ``(3, 3, 6)``/``(3, 3, 3, 6)`` arrays of the
        second/third-order rows.  Same result as the per-moment formulas
        (``test_region_moments_vectorised.py``, to 1e-12).
        """
        try:
            m, n = estimates
        except (TypeError, ValueError):
            raise FeatureError('estimates must be (moments up to order 5, n)') from None
        R = moments_interaction_array(m, n, REGION, 3)       # (20, 6) rows, exponent order
        m0, m1r, M2, M3 = _tensors(_moment_vector(m))
        L0, L1, dM2, dM3 = _tensors(R)
        g, m1, mu = _centred(m0, m1r, M2)
        Lg = (L1 - g[:, None] * L0) / m0                      # 2.82–2.84
        dmu = (dM2 - (L1[:, None, :] * m1[None, :, None] + m1[:, None, None] * L1[None, :, :]) / m0
               + (m1[:, None] * m1[None, :])[:, :, None] * L0 / (m0 * m0))
        t, t2 = np.trace(mu), np.trace(mu @ mu)
        dt = np.einsum('aaj->j', dmu)
        dt2 = 2.0 * np.einsum('ab,abj->j', mu, dmu)
        T = _third(g, m0, M2, M3)
        dX = Lg[:, None, None, :] * M2[:, :, None] + g[:, None, None, None] * dM2
        gg = g[:, None] * g
        ggg = gg[:, :, None] * g
        dggg = (Lg[:, None, :] * g[:, None])[:, :, None, :] * g[:, None]
        dggg = dggg + dggg.transpose(1, 0, 2, 3) + dggg.transpose(1, 2, 0, 3)
        dT = (dM3 - dX - dX.transpose(1, 0, 2, 3) - dX.transpose(1, 2, 0, 3)
              + 2.0 * (ggg[..., None] * L0) + 2.0 * m0 * dggg)
        q = np.einsum('abc,abc->', T, T)
        dq = 2.0 * np.einsum('abc,abcj->j', T, dT)
        # φ_z (2.100) as rotation_angles_interaction_matrix, which also checks φ_x and φ_y
        for num, d1, d2 in _ANGLE_INDEX:
            x, y = mu[d1] - mu[d2], 2.0 * mu[num]
            if x * x + y * y <= 0:
                raise SingularConfiguration('orientation angle undefined (isotropic moments)')
        x, y = mu[0, 0] - mu[1, 1], 2.0 * mu[0, 1]
        dy, dx = 2.0 * dmu[0, 1], dmu[0, 0] - dmu[1, 1]
        return np.stack([
            Lg[0], Lg[1],
            -0.5 * m0 ** -1.5 * L0,
            dt2 / t ** 2 - 2.0 * t2 * dt / t ** 3,
            dq / m0 ** 5 - 5.0 * q * L0 / m0 ** 6,
            0.5 * (x * dy - y * dx) / (x * x + y * y)])
