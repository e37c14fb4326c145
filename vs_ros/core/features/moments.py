"""
Spherical moments and the features built from them (thesis §2.4, App. D, E; digest §3.4).

A spherical moment ``m_ijk = ∬_{D_s} p_sx^i p_sy^j p_sz^k ds`` (2.61) of the
spherical image ``D_s`` is computed here from samples: unit vectors ``p_s``
with per-sample weights — the area element ``ds`` of a region (the vision
side supplies the image→sphere weights of 2.63, 2.64, D.7), or 1 for a point
cloud (2.65).  Moments are kept in a dict keyed by the exponent ``(i, j, k)``.

Interaction matrices follow (2.68)/(2.70)/(2.71): ``kind='region'`` for a
region bounded by a closed contour whose 3D points satisfy
``1/‖P‖ = n·p_s`` (limb surface, or the plane of a planar object), and
``kind='cloud'`` for a point cloud on such a surface.  Derived features:

* centroid ``g_d`` (2.62, 2.82–2.84) and centred moments (§2.4.3);
* rotation invariants ``ι1 = tr M_s``, ``ι2 = det M_s``, ``ι3 = Σ 2×2 principal
  minors`` of the inertia matrix (2.77–2.79) — :class:`SphericalMomentInvariants`;
* orientation angles ``φ_x, φ_y, φ_z`` from centred second-order moments
  (2.95–2.100);
* the sphere's ``s_n1 = O/R = η g_d`` (2.105–2.106).

A quadrature of a spherical cap's moments of any order is provided for
simulation and tests (the closed-form moments of a sphere's dome, App. E,
are in :mod:`.spheres`, which builds on this module; this module imports no
other feature module).
"""

from __future__ import annotations

from functools import lru_cache
from itertools import product

import numpy as np

from .base import Feature, FeatureError, SingularConfiguration
from ..geometry.se3 import skew
from ..geometry.vectors import cross

REGION, CLOUD = 'region', 'cloud'

Moments = dict  # {(i, j, k): float}


def moment_exponents(order: int) -> list[tuple[int, int, int]]:
    """All exponents ``(i, j, k)`` with ``i + j + k <= order``, by increasing order."""
    order = int(order)
    if order < 0:
        raise FeatureError(f'moment order must be >= 0, got {order}')
    return list(_exponents(order))


@lru_cache(maxsize=None)
def _exponents(order: int) -> tuple[tuple[int, int, int], ...]:
    return tuple(sorted((e for e in product(range(order + 1), repeat=3) if sum(e) <= order),
                        key=lambda e: (sum(e), tuple(-x for x in e))))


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
    """``Σ w x^i y^j z^k`` for every exponent up to ``order`` (one matrix product for all)."""
    flat = power_sum_array(X, w, order).ravel().tolist()
    o1 = order + 1
    return {e: flat[(e[0] * o1 + e[1]) * o1 + e[2]] for e in _exponents(order)}


def power_sum_array(X: np.ndarray, w: np.ndarray, order: int) -> np.ndarray:
    """
    ``D[i, j, k] = Σ_n w_n x_n^i y_n^j z_n^k`` for ``0 <= i, j, k <= order`` (dense).

    ``(w x^i) · (y^j z^k)``: one ``(order+1) × N`` by ``N × (order+1)²`` product;
    entries with ``i + j + k > order`` are computed too (not moments of that order).
    """
    o1 = order + 1
    N = X.shape[0]
    pw = np.empty((o1, N, 3))                      # pw[a, n, c] = X[n, c] ** a
    pw[0] = 1.0
    for a in range(1, o1):
        np.multiply(pw[a - 1], X, out=pw[a])
    A = pw[:, :, 0] * w
    B = (pw[:, None, :, 1] * pw[None, :, :, 2]).reshape(o1 * o1, N)
    pad = -N % _CHUNK
    if pad:                                        # zero samples up to whole chunks
        A = np.concatenate([A, np.zeros((o1, pad))], axis=1)
        B = np.concatenate([B, np.zeros((o1 * o1, pad))], axis=1)
    C = (N + pad) // _CHUNK
    # one product per chunk, then the chunk sums added: the rounding of a sum of
    # _CHUNK + C terms, not of N (a single N-term product is ~10x less accurate here)
    part = np.matmul(A.reshape(o1, C, _CHUNK).transpose(1, 0, 2),
                     B.reshape(o1 * o1, C, _CHUNK).transpose(1, 2, 0))    # (C, o1, o1²)
    return part.sum(axis=0).reshape(o1, o1, o1)


#: samples per partial sum of :func:`power_sum_array`
_CHUNK = 32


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
    rows = moments_interaction_array(m, n, kind, order)
    return dict(zip(_exponents(int(order)), rows))


@lru_cache(maxsize=None)
def _interaction_plan(order: int):
    """
    Gather indices of :func:`moment_interaction_matrix` for every exponent, vectorised.

    Into the moments up to ``order + 2`` laid out densely with a zero border
    (index ``e + 1``, so ``e_b = −1`` reads 0): per exponent ``k``, the flat
    indices of ``k + e_b + e_c`` and ``k − e_b + e_c`` (3 × 3), of ``k``, and of
    the two moments of each ω entry with their coefficients.
    """
    S = order + 5
    exps = np.array(_exponents(order), dtype=int)              # (K, 3)
    need = _exponents(order + 2)

    def flat(e):
        e = np.asarray(e) + 1
        return (e[..., 0] * S + e[..., 1]) * S + e[..., 2]

    U = np.eye(3, dtype=int)
    plus = exps[:, None, None, :] + U[None, :, None, :] + U[None, None, :, :]
    minus = exps[:, None, None, :] - U[None, :, None, :] + U[None, None, :, :]
    i, j, l_ = exps[:, 0], exps[:, 1], exps[:, 2]

    def pair(a, b):
        return np.stack([flat(np.stack(a, 1)), flat(np.stack(b, 1))], 1)

    w_idx = np.stack([pair((i, j - 1, l_ + 1), (i, j + 1, l_ - 1)),
                      pair((i + 1, j, l_ - 1), (i - 1, j, l_ + 1)),
                      pair((i - 1, j + 1, l_), (i + 1, j - 1, l_))], 1)     # (K, 3, 2)
    w_coef = np.stack([np.stack([j, -l_], 1), np.stack([l_, -i], 1), np.stack([i, -j], 1)],
                      1).astype(float)
    # a moment index that is negative never contributes (its coefficient is 0, or it is the
    # zero border); clamp so that every index stays inside the array
    clamp = np.clip
    return (S, need, flat(np.array(need)), clamp(flat(plus), 0, S ** 3 - 1),
            clamp(flat(minus), 0, S ** 3 - 1), flat(exps), exps.sum(1).astype(float),
            exps.astype(float), clamp(w_idx, 0, S ** 3 - 1), w_coef)


def moments_interaction_array(m: Moments, n, kind: str = REGION, order: int = 2) -> np.ndarray:
    """
    Rows ``L_m_ijk`` (K × 6) of every exponent up to ``order``, in :func:`moment_exponents` order.

    :func:`moment_interaction_matrix` (thesis 2.71) for all exponents at once:
    the moments are gathered into ``m_{k+e_b+e_c}`` and ``m_{k−e_b+e_c}``
    arrays and contracted with ``n``.  Needs the moments up to ``order + 2``.
    """
    kind = _check_kind(kind)
    n = _as_plane(n)
    order = int(order)
    S, need, need_idx, i_plus, i_minus, i_k, tot, kexp, i_w, c_w = _interaction_plan(order)
    try:
        vals = [m[e] for e in need]
    except KeyError:
        missing = next(e for e in need if e not in m)
        raise FeatureError(f'moment m{missing} is needed but missing '
                           '(compute higher orders)') from None
    P = np.zeros(S ** 3)
    P[need_idx] = vals
    # a moment beyond order + 2 is never read: the plan's indices stay within the needed ones
    lam, delta = (tot + 3.0, 1.0) if kind == REGION else (tot, 0.0)
    out = np.empty((len(i_k), 6))
    # the sum over c in the order of moment_interaction_matrix (same rounding, same rows)
    Mp, Mm = P[i_plus], P[i_minus]                             # (K, 3, 3): [k, b, c]
    lam = lam[:, None]
    acc = -delta * n * P[i_k][:, None]
    for c in range(3):
        acc += n[c] * (lam * Mp[:, :, c] - kexp * Mm[:, :, c])
    out[:, :3] = acc
    W = P[i_w]
    out[:, 3:] = c_w[:, :, 0] * W[:, :, 0] + c_w[:, :, 1] * W[:, :, 1]
    return out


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


# --------------------------------------------------------------------------- sphere via moments
def sphere_centre_from_centroid(g_d) -> np.ndarray:
    """
    ``s = η g_d = o_s/r = O/R``, ``η = 1/(‖g_d‖√(1 − (2‖g_d‖−1)²))`` (thesis 2.103–2.105).

    Valid for a sphere's dome, whose centroid satisfies ½ < ‖g_d‖ < 1.
    """
    g = np.asarray(g_d, dtype=float).reshape(-1)
    if g.shape != (3,) or not np.isfinite(g).all():
        raise FeatureError(f'g_d must be a finite 3-vector, got {g_d!r}')
    a = float(np.linalg.norm(g))
    if not 0.5 < a < 1.0:
        raise FeatureError(f'‖g_d‖ = {a} is not in (1/2, 1): not the dome of a sphere '
                           'seen from outside')
    return g / (a * np.sqrt(1.0 - (2.0 * a - 1.0) ** 2))


def sphere_centre_from_centroid_jacobian(g_d) -> np.ndarray:
    """``∂s/∂g_d = η(I3 + 2(4‖g_d‖ − 3)‖g_d‖ s sᵀ)`` (thesis 2.106)."""
    g = np.asarray(g_d, dtype=float).reshape(3)
    s = sphere_centre_from_centroid(g)
    a = float(np.linalg.norm(g))
    eta = 1.0 / (a * np.sqrt(1.0 - (2.0 * a - 1.0) ** 2))
    return eta * (np.eye(3) + 2.0 * (4.0 * a - 3.0) * a * np.outer(s, s))


def cap_quadrature(axis, half_angle: float, n_polar: int = 24, n_azimuth: int = 48):
    """
    Nodes ``p_s`` (N, 3) and weights ``ds`` of a spherical cap (Gauss–Legendre × trapezoid).

    Exact to rounding for moments of order < ``min(n_azimuth, 2 n_polar)``
    of the cap of angular radius ``half_angle`` about the unit ``axis``.
    """
    axis = np.asarray(axis, dtype=float).reshape(3)
    nrm = np.linalg.norm(axis)
    if not nrm > 0 or not 0 < half_angle < np.pi:
        raise FeatureError('cap axis must be non-zero and 0 < half_angle < π')
    axis = axis / nrm
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    e1 = cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = cross(axis, e1)
    x, wx = np.polynomial.legendre.leggauss(int(n_polar))
    phi = 0.5 * half_angle * (x + 1.0)
    wphi = 0.5 * half_angle * wx * np.sin(phi)
    th = 2.0 * np.pi * np.arange(int(n_azimuth)) / int(n_azimuth)
    P, T = np.meshgrid(phi, th, indexing='ij')
    ps = (np.cos(P)[..., None] * axis + np.sin(P)[..., None]
          * (np.cos(T)[..., None] * e1 + np.sin(T)[..., None] * e2))
    w = np.repeat(wphi, th.size) * (2.0 * np.pi / th.size)
    return ps.reshape(-1, 3), w


# --------------------------------------------------------------------------- families
class SphericalMomentInvariants(Feature):
    """
    Rotation invariants ``(ι2, ι3, ‖g_d‖)`` of spherical moments (thesis 2.78, 2.79, §2.4.2).

    ``ι1`` is left out: it is constant (N) for a point cloud.  ``L`` has a
    zero ω block.  Geometry and estimates: the moment dict up to order 4 and
    the surface parameters ``n`` (``1/‖P‖ = n·p_s``), or, for a point cloud,
    per-point inverse distances.
    """

    name = 'spherical_moment_invariants'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def __init__(self, kind: str = CLOUD):
        self.kind = _check_kind(kind)

    def labels(self) -> tuple[str, ...]:
        return ('iota2', 'iota3', 'norm_gd')

    def from_moments(self, m: Moments) -> np.ndarray:
        """``(ι2, ι3, ‖g_d‖)`` from the moment dict."""
        io = rotation_invariants(m)
        return np.array([io[1], io[2], np.linalg.norm(centroid(m))])

    def from_geometry(self, geometry) -> np.ndarray:
        """From samples ``(ps, weights)`` (weights None for a point cloud)."""
        ps, w = geometry
        return self.from_moments(spherical_moments(ps, w, 2))

    def interaction_matrix(self, s, estimates) -> np.ndarray:
        """Rows of ``(ι2, ι3, ‖g_d‖)``; ``estimates = (m, n)`` or ``(m, Lm)``, ``Lm`` a dict."""
        m, Lm = _moments_and_rows(estimates, self.kind, 2)
        io = rotation_invariants_interaction_matrix(m, Lm)
        g = centroid(m)
        Lg = centroid_interaction_matrix(m, Lm)
        return np.vstack([io[1], io[2], g @ Lg / np.linalg.norm(g)])


def _moments_and_rows(estimates, kind: str, order: int):
    try:
        m, extra = estimates
    except (TypeError, ValueError):
        raise FeatureError('estimates must be (moments, n) or (moments, L_moments)') from None
    if isinstance(extra, dict):
        return m, extra
    return m, moments_interaction(m, extra, kind, order)
