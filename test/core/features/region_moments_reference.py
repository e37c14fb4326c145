"""
Reference (loop-based) spherical moments of a polygon, for the equality tests of issue 18.

A frozen copy of ``vs_ros.core.features.moments`` (moments and their rows),
``planar_regions`` and ``image_moments.polygon_quadrature``/``plane_parameters`` as
they were before they were vectorised (commit 7add7ca).  The tests check that
the vectorised implementation gives the same ``s`` and ``L`` to 1e-12; the
benchmarks time both in one run.  Not used by the package.
"""

# flake8: noqa
from __future__ import annotations

from itertools import product

import numpy as np

from vs_ros.core.features.base import Feature, FeatureError, SingularConfiguration
from vs_ros.core.geometry.se3 import skew

REGION, CLOUD = 'region', 'cloud'

Moments = dict  # {(i, j, k): float}

MOMENT_ORDER = 5


def moment_exponents(order: int) -> list[tuple[int, int, int]]:
    """All exponents ``(i, j, k)`` with ``i + j + k <= order``, by increasing order."""
    order = int(order)
    if order < 0:
        raise FeatureError(f'moment order must be >= 0, got {order}')
    return sorted((e for e in product(range(order + 1), repeat=3) if sum(e) <= order),
                  key=lambda e: (sum(e), tuple(-x for x in e)))


def _as_samples(ps, weights) -> tuple[np.ndarray, np.ndarray]:
    ps = np.asarray(ps, dtype=float)
    if ps.ndim != 2 or ps.shape[1] != 3 or ps.shape[0] == 0:
        raise FeatureError(f'expected (N, 3) unit vectors with N >= 1, got shape {ps.shape}')
    if not np.isfinite(ps).all():
        raise FeatureError('unit vectors contain NaN or inf')
    if np.abs(np.linalg.norm(ps, axis=1) - 1.0).max() > 1e-6:
        raise FeatureError('spherical moments need unit vectors p_s (‖p_s‖ = 1)')
    if weights is None:
        w = np.ones(ps.shape[0])
    else:
        w = np.asarray(weights, dtype=float).reshape(-1)
        if w.shape != (ps.shape[0],) or not np.isfinite(w).all() or np.any(w < 0):
            raise FeatureError('weights must be (N,) finite and >= 0')
    if w.sum() <= 0:
        raise FeatureError('the samples have zero total weight')
    return ps, w


def _power_sums(X: np.ndarray, w: np.ndarray, order: int) -> Moments:
    """``Σ w x^i y^j z^k`` for every exponent up to ``order``."""
    pw = np.ones((order + 1,) + X.shape)          # pw[a, n, c] = X[n, c] ** a
    for a in range(1, order + 1):
        pw[a] = pw[a - 1] * X
    return {e: float(np.dot(w, pw[e[0], :, 0] * pw[e[1], :, 1] * pw[e[2], :, 2]))
            for e in moment_exponents(order)}


def spherical_moments(ps, weights=None, order: int = 2) -> Moments:
    """
    Spherical moments ``m_ijk = Σ w p_sx^i p_sy^j p_sz^k`` up to ``order`` (thesis 2.61, 2.65).

    ``weights`` are the samples' area elements on the sphere for a region
    (a Riemann sum of 2.61/2.63), or ``None`` (all 1) for a point cloud (2.65).
    """
    ps, w = _as_samples(ps, weights)
    return _power_sums(ps, w, order)


def central_spherical_moments(ps, weights=None, order: int = 2) -> Moments:
    """Centred moments ``μ_ijk = Σ w (p_s − g_d)^(i,j,k)`` (thesis 2.94), ``g_d`` the centroid."""
    ps, w = _as_samples(ps, weights)
    g = w @ ps / w.sum()
    return _power_sums(ps - g, w, order)


def _get(m: Moments, e) -> float:
    if min(e) < 0:
        return 0.0
    try:
        return m[tuple(e)]
    except KeyError:
        raise FeatureError(f'moment m{e} is needed but missing (compute higher orders)') from None


def centroid(m: Moments) -> np.ndarray:
    """``g_d = (m100, m010, m001)/m000`` (thesis 2.62)."""
    m0 = _get(m, (0, 0, 0))
    if not m0 > 0:
        raise FeatureError(f'm000 must be > 0, got {m0}')
    return np.array([_get(m, (1, 0, 0)), _get(m, (0, 1, 0)), _get(m, (0, 0, 1))]) / m0


def inertia_matrix(m: Moments) -> np.ndarray:
    """``M_s``, the second-order moments as a symmetric 3×3 matrix (thesis §2.4.2)."""
    M = np.empty((3, 3))
    for a in range(3):
        for b in range(3):
            e = [0, 0, 0]
            e[a] += 1
            e[b] += 1
            M[a, b] = _get(m, e)
    return M


# --------------------------------------------------------------------------- interaction
_UNIT = np.eye(3, dtype=int)


def _check_kind(kind: str) -> str:
    if kind not in (REGION, CLOUD):
        raise FeatureError(f"kind must be 'region' or 'cloud', got {kind!r}")
    return kind


def _as_plane(n) -> np.ndarray:
    n = np.asarray(n, dtype=float).reshape(-1)
    if n.shape != (3,) or not np.isfinite(n).all():
        raise FeatureError(f'the surface parameters n must be a finite 3-vector, got {n!r}')
    return n


def moment_interaction_matrix(m: Moments, ijk, n, kind: str = REGION) -> np.ndarray:
    """
    Row ``L_m_ijk`` (6,) of a spherical moment (thesis 2.68, 2.70, unified in 2.71).

    ``L_{v_b} = Σ_c n_c(λ m_{k+e_b+e_c} − k_b m_{k−e_b+e_c}) − δ n_b m_k`` with
    ``λ = |k|+3, δ = 1`` for a region and ``λ = |k|, δ = 0`` for a point
    cloud; ``L_{ω_x} = j m_{i,j−1,k+1} − k m_{i,j+1,k−1}`` and cyclic.  Needs
    the moments up to order ``|k| + 2``.
    """
    kind = _check_kind(kind)
    n = _as_plane(n)
    k = np.asarray(ijk, dtype=int).reshape(3)
    order = int(k.sum())
    lam, delta = (order + 3, 1.0) if kind == REGION else (order, 0.0)
    mk = _get(m, k)
    L = np.zeros(6)
    for b in range(3):
        acc = -delta * n[b] * mk
        for c in range(3):
            acc += n[c] * (lam * _get(m, k + _UNIT[b] + _UNIT[c])
                           - k[b] * _get(m, k - _UNIT[b] + _UNIT[c]))
        L[b] = acc
    i, j, l_ = k
    L[3] = j * _get(m, (i, j - 1, l_ + 1)) - l_ * _get(m, (i, j + 1, l_ - 1))
    L[4] = l_ * _get(m, (i + 1, j, l_ - 1)) - i * _get(m, (i - 1, j, l_ + 1))
    L[5] = i * _get(m, (i - 1, j + 1, l_)) - j * _get(m, (i + 1, j - 1, l_))
    return L


def moments_interaction(m: Moments, n, kind: str = REGION, order: int = 2) -> dict:
    """``{(i, j, k): L_m_ijk}`` for every exponent up to ``order`` (needs moments to order + 2)."""
    return {e: moment_interaction_matrix(m, e, n, kind) for e in moment_exponents(order)}


def point_cloud_moments_interaction(ps, inv_dist, order: int = 2) -> dict:
    """
    Exact ``{(i,j,k): L_m_ijk}`` of a point cloud with per-point ``1/‖P_i‖`` (2.69 with 2.11).

    For non-planar clouds, where no single ``n`` gives ``1/‖P‖ = n·p_s``.
    """
    ps, _ = _as_samples(ps, None)
    inv_dist = np.broadcast_to(np.asarray(inv_dist, dtype=float), (ps.shape[0],))
    if not np.isfinite(inv_dist).all() or np.any(inv_dist <= 0):
        raise FeatureError('1/‖P_i‖ must be finite and > 0')
    N = ps.shape[0]
    Lp = np.empty((N, 3, 6))                      # thesis 2.11 per point
    Lp[:, :, :3] = (ps[:, :, None] * ps[:, None, :] - np.eye(3)) * inv_dist[:, None, None]
    Lp[:, :, 3:] = skew(ps)
    pw = np.ones((order + 1, N, 3))
    for a in range(1, order + 1):
        pw[a] = pw[a - 1] * ps
    out = {}
    for e in moment_exponents(order):
        grad = np.zeros((N, 3))
        for c in range(3):
            if e[c] == 0:
                continue
            f = np.full(N, float(e[c]))
            for d in range(3):
                f = f * pw[e[d] - (1 if d == c else 0), :, d]
            grad[:, c] = f
        out[e] = np.einsum('nc,ncj->j', grad, Lp)
    return out


def _lm(Lm: dict, e) -> np.ndarray:
    if min(e) < 0:
        return np.zeros(6)
    return Lm[tuple(e)]


def centroid_interaction_matrix(m: Moments, Lm: dict) -> np.ndarray:
    """
    ``L_g_d = (L_m1 − g_d L_m000)/m000`` (3×6; thesis 2.82–2.84 expand it for a region).

    ``Lm`` maps exponents to moment rows (:func:`moments_interaction` or
    :func:`point_cloud_moments_interaction`); its ω part is ``[g_d]×``.
    """
    g = centroid(m)
    m0 = _get(m, (0, 0, 0))
    L0 = _lm(Lm, (0, 0, 0))
    return np.stack([(_lm(Lm, tuple(_UNIT[a])) - g[a] * L0) / m0 for a in range(3)])


def central_second_moments(m: Moments) -> np.ndarray:
    """Centred inertia ``μ_ab = m_ab − m_a m_b/m000`` (3×3; thesis §2.4.3 relations)."""
    m0 = _get(m, (0, 0, 0))
    m1 = centroid(m) * m0
    return inertia_matrix(m) - np.outer(m1, m1) / m0


def central_second_moments_interaction(m: Moments, Lm: dict) -> np.ndarray:
    """``∂μ_ab/∂v_c`` as a (3, 3, 6) array, by the quotient rule on the raw moments."""
    m0 = _get(m, (0, 0, 0))
    m1 = centroid(m) * m0
    L0 = _lm(Lm, (0, 0, 0))
    L1 = [_lm(Lm, tuple(_UNIT[a])) for a in range(3)]
    out = np.empty((3, 3, 6))
    for a in range(3):
        for b in range(3):
            Lab = _lm(Lm, tuple(_UNIT[a] + _UNIT[b]))
            out[a, b] = (Lab - (L1[a] * m1[b] + m1[a] * L1[b]) / m0
                         + m1[a] * m1[b] * L0 / (m0 * m0))
    return out


def inertia_interaction(Lm: dict) -> np.ndarray:
    """``∂M_s/∂v_c`` as a (3, 3, 6) array."""
    out = np.empty((3, 3, 6))
    for a in range(3):
        for b in range(3):
            out[a, b] = _lm(Lm, tuple(_UNIT[a] + _UNIT[b]))
    return out


def rotation_invariants(m: Moments) -> np.ndarray:
    """
    ``(ι1, ι2, ι3) = (tr M_s, det M_s, Σ principal 2×2 minors)`` (thesis 2.77–2.79).

    The thesis's (2.80)/(2.81) print the matrix of ι3 under the label ι2 and
    vice versa (digest §7; checked in the tests).
    """
    M = inertia_matrix(m)
    t = np.trace(M)
    return np.array([t, np.linalg.det(M), 0.5 * (t * t - np.trace(M @ M))])


def rotation_invariants_interaction_matrix(m: Moments, Lm: dict) -> np.ndarray:
    """Rows of ``(ι1, ι2, ι3)`` (3×6): ``dι2 = tr(adj M dM)``, ``dι3 = tr((tr M I − M) dM)``."""
    M = inertia_matrix(m)
    dM = inertia_interaction(Lm)
    cof = np.array([[np.linalg.det(np.delete(np.delete(M, a, 0), b, 1)) * (-1) ** (a + b)
                     for b in range(3)] for a in range(3)])      # cofactors (= adjᵀ)
    G3 = np.trace(M) * np.eye(3) - M
    return np.stack([np.einsum('aaj->j', dM),
                     np.einsum('ab,abj->j', cof, dM),
                     np.einsum('ab,abj->j', G3, dM)])


#: (numerator index pair, denominator pairs) for φ_x, φ_y, φ_z (thesis 2.95–2.97)
_ANGLE_INDEX = (((1, 2), (1, 1), (2, 2)), ((0, 2), (0, 0), (2, 2)), ((0, 1), (0, 0), (1, 1)))


def rotation_angles(m: Moments) -> np.ndarray:
    """``φ_x, φ_y, φ_z = ½ atan2(2μ_ab, μ_aa − μ_bb)`` (thesis 2.95–2.97; atan2, digest §6.3)."""
    mu = central_second_moments(m)
    out = np.empty(3)
    for a, (num, d1, d2) in enumerate(_ANGLE_INDEX):
        y, x = 2.0 * mu[num], mu[d1] - mu[d2]
        if np.hypot(x, y) < 1e-14 * max(1.0, np.abs(mu).max()):
            raise SingularConfiguration(f'orientation angle {"xyz"[a]} undefined '
                                        '(isotropic second moments in that plane)')
        out[a] = 0.5 * np.arctan2(y, x)
    return out


def rotation_angles_interaction_matrix(m: Moments, Lm: dict) -> np.ndarray:
    """Rows of ``(φ_x, φ_y, φ_z)`` (3×6) by the chain rule (thesis 2.98–2.100)."""
    mu = central_second_moments(m)
    dmu = central_second_moments_interaction(m, Lm)
    out = np.empty((3, 6))
    for a, (num, d1, d2) in enumerate(_ANGLE_INDEX):
        y, x = 2.0 * mu[num], mu[d1] - mu[d2]
        dy, dx = 2.0 * dmu[num], dmu[d1] - dmu[d2]
        q = x * x + y * y
        if q <= 0:
            raise SingularConfiguration('orientation angle undefined (isotropic moments)')
        out[a] = 0.5 * (x * dy - y * dx) / q
    return out




def polygon_quadrature(vertices, n: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """
    Nodes (N, 2) and weights of a simple image polygon (fan of Duffy-mapped triangles).

    Exact to rounding for polynomials of degree ``<= 2n − 2``; the weights
    are signed so that the total is the polygon's area whatever the vertex
    order.
    """
    V = np.asarray(vertices, dtype=float)
    if V.ndim != 2 or V.shape[1] != 2 or V.shape[0] < 3 or not np.isfinite(V).all():
        raise FeatureError(f'a polygon needs >= 3 finite 2D vertices, got shape {V.shape}')
    t, wt = np.polynomial.legendre.leggauss(int(n))
    t, wt = 0.5 * (t + 1.0), 0.5 * wt
    U, W = np.meshgrid(t, t, indexing='ij')
    WU = np.outer(wt, wt)
    pts, wts = [], []
    for k in range(1, V.shape[0] - 1):
        a, b, c = V[0], V[k], V[k + 1]
        det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        P = a + U[..., None] * (b - a) + (U * W)[..., None] * (c - b)
        pts.append(P.reshape(-1, 2))
        wts.append((WU * U * det).reshape(-1))
    pts, wts = np.concatenate(pts), np.concatenate(wts)
    area = wts.sum()
    if abs(area) <= 1e-300:
        raise FeatureError('the polygon has zero area')
    return pts, wts * np.sign(area)


def plane_parameters(cP) -> np.ndarray:
    """``n`` with ``n·P = 1`` (``1/Z = n_x x + n_y y + n_z``) through N >= 3 coplanar points."""
    cP = np.asarray(cP, dtype=float)
    if cP.ndim != 2 or cP.shape[1] != 3 or cP.shape[0] < 3:
        raise FeatureError(f'need >= 3 points (N, 3), got shape {cP.shape}')
    n, res, rank, _ = np.linalg.lstsq(cP, np.ones(cP.shape[0]), rcond=None)
    if rank < 3:
        raise FeatureError('the points are collinear or their plane contains the camera centre')
    if np.abs(cP @ n - 1.0).max() > 1e-8:
        raise FeatureError('the points are not coplanar')
    return n



def polygon_in_plane(cP) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Return ``(origin, e1, e2, uv)``: an in-plane frame of a 3D polygon and its 2D vertices."""
    cP = np.asarray(cP, dtype=float)
    if cP.ndim != 2 or cP.shape[1] != 3 or cP.shape[0] < 3 or not np.isfinite(cP).all():
        raise FeatureError(f'a polygon needs >= 3 finite 3D vertices, got shape {cP.shape}')
    o = cP.mean(axis=0)
    d = cP - o
    # Newell's normal: robust for non-convex polygons
    nrm = np.cross(d, np.roll(d, -1, axis=0)).sum(axis=0)
    if not np.linalg.norm(nrm) > 1e-12 * max(1.0, np.abs(d).max()) ** 2:
        raise FeatureError('the polygon has zero area')
    nrm /= np.linalg.norm(nrm)
    if np.abs(d @ nrm).max() > 1e-9 * max(1.0, np.abs(d).max()):
        raise FeatureError('the polygon is not planar')
    e1 = d[int(np.argmax(np.linalg.norm(d, axis=1)))]
    e1 = e1 - (e1 @ nrm) * nrm
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(nrm, e1)
    return o, e1, e2, np.stack([d @ e1, d @ e2], axis=1)


def polygon_plane(cP) -> np.ndarray:
    """``n`` with ``n·P = 1`` of a planar polygon's plane (camera frame; digest §3.4)."""
    return plane_parameters(np.asarray(cP, dtype=float))


def polygon_spherical_moments(cP, order: int = MOMENT_ORDER, n: int = 16) -> Moments:
    """
    Spherical moments (thesis 2.61) of a planar 3D polygon's image, by in-plane quadrature.

    ``ds = |h| dA/‖P‖³``, ``h`` the distance of the polygon's plane to the
    camera centre; the polygon must lie in front of that plane's horizon,
    which holds whenever ``h > 0`` (the camera is not in the plane).
    """
    o, e1, e2, uv = polygon_in_plane(cP)
    h = abs(float(np.cross(e1, e2) @ o))
    if not h > 1e-9:
        raise SingularConfiguration("the camera is in the polygon's plane")
    pts, w = polygon_quadrature(uv, n)
    P = o + pts[:, :1] * e1 + pts[:, 1:] * e2
    r = np.linalg.norm(P, axis=1)
    return _signed_moments(P / r[:, None], w * h / r ** 3, order)


def _signed_moments(ps: np.ndarray, w: np.ndarray, order: int) -> Moments:
    """Moments of a signed quadrature (a non-convex polygon's fan has negative weights)."""
    pos, neg = w > 0, w < 0
    mp = spherical_moments(ps[pos], w[pos], order)
    if not neg.any():
        return mp
    mn = spherical_moments(ps[neg], -w[neg], order)
    return {e: mp[e] - mn[e] for e in mp}


def _raw(m: Moments, *axes: int) -> float:
    e = [0, 0, 0]
    for a in axes:
        e[a] += 1
    try:
        return m[tuple(e)]
    except KeyError:
        raise FeatureError(f'moment m{tuple(e)} is needed but missing') from None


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
        g = centroid(m)
        m0 = _raw(m)
        mu = central_second_moments(m)
        t = np.trace(mu)
        if not t > 0:
            raise SingularConfiguration('the region has no extent (tr μ = 0)')
        T = central_third_moments(m)
        phi_z = rotation_angles(m)[2]
        return np.array([g[0], g[1], 1.0 / np.sqrt(m0), np.trace(mu @ mu) / t ** 2,
                         np.einsum('abc,abc->', T, T) / m0 ** 5, phi_z])

    def from_geometry(self, geometry) -> np.ndarray:
        """From the polygon's camera-frame vertices (N, 3)."""
        return self.from_moments(polygon_spherical_moments(geometry, 3))

    def interaction_matrix(self, s, estimates) -> np.ndarray:
        """Rows of the six features (6 × 6); ``estimates = (m, n)``, moments to order 5."""
        try:
            m, n = estimates
        except (TypeError, ValueError):
            raise FeatureError('estimates must be (moments up to order 5, n)') from None
        Lm = moments_interaction(m, n, REGION, 3)
        m0 = _raw(m)
        Lg = centroid_interaction_matrix(m, Lm)
        L0 = Lm[(0, 0, 0)]
        mu = central_second_moments(m)
        dmu = central_second_moments_interaction(m, Lm)
        t, t2 = np.trace(mu), np.trace(mu @ mu)
        dt = np.einsum('aaj->j', dmu)
        dt2 = 2.0 * np.einsum('ab,abj->j', mu, dmu)
        T = central_third_moments(m)
        dT = central_third_moments_interaction(m, Lm)
        q = np.einsum('abc,abc->', T, T)
        dq = 2.0 * np.einsum('abc,abcj->j', T, dT)
        return np.stack([
            Lg[0], Lg[1],
            -0.5 * m0 ** -1.5 * L0,
            dt2 / t ** 2 - 2.0 * t2 * dt / t ** 3,
            dq / m0 ** 5 - 5.0 * q * L0 / m0 ** 6,
            rotation_angles_interaction_matrix(m, Lm)[2]])
