"""
Classical 2D image moments and the translation invariants of thesis §2.4.3 (perspective).

A moment ``m_ij = ∬_R x^i y^j dx dy`` of an image region ``R`` (metric image
coordinates) is computed here from samples ``(x, y)`` with weights — the area
elements of a quadrature of the region (:func:`polygon_quadrature`), or 1 for a
point cloud (``m_ij = Σ x^i y^j``).  Moments are dicts keyed by ``(i, j)``.
Centred moments ``μ_ij = ∬ (x − g_x)^i (y − g_y)^j`` (thesis 2.85),
``g = (m10, m01)/m00``, follow from the raw ones by the binomial expansion.

Interaction matrices (perspective camera, the region's or cloud's 3D points on
the plane ``n·P = 1``, i.e. ``1/Z = n_x x + n_y y + n_z``):

* raw moments (Chaumette 2004; the planar analogue of 2.68/2.70):
  ``kind='region'`` adds the area-divergence terms of a region bounded by a
  closed contour, ``kind='cloud'`` is the sum over the points;
* centred moments of a region, closed form (2.91) — checked against finite
  differences and against the chain rule through the raw moments
  (:func:`central_moments_interaction_chain`, which also serves clouds);
  when the plane is parallel to the image (``n_x = n_y = 0``) the ``v_x, v_y``
  entries vanish: the invariance of (2.86)–(2.90);
* Tahri's ``(μ20μ02 − μ11²)/((μ20 − μ02)² + 4μ11²)`` (quoted after 2.91): a
  scale invariant of x–y translation invariants, so its ``v`` block vanishes
  when — and only when — the plane is parallel to the image;
* the affine invariant ``s = (μ20μ02 − μ11²)/m00⁴`` (2.92) of a region, whose
  row is ``[0, 0, s_vz, s_ωx, s_ωy, 0]`` for any plane orientation (2.93):
  camera translations along x, y and the rotation about z move a planar
  region's image by an affine map.  (For a point cloud ``m00 = N`` does not
  scale and (2.92) is not invariant.)  :class:`AffineMomentInvariant`.

The thesis's negative result (no such invariants from catadioptric or
spherical centred moments, Tables 2.4–2.5) is not an implementation.
"""

from __future__ import annotations

from functools import lru_cache
from math import comb

import numpy as np

from .base import Feature, FeatureError
from .moments import _as_plane, _check_kind, CLOUD, REGION  # noqa: F401 (CLOUD re-exported)


ImageMoments = dict  # {(i, j): float}


def image_moment_exponents(order: int) -> list[tuple[int, int]]:
    """All exponents ``(i, j)`` with ``i + j <= order``, by increasing order."""
    order = int(order)
    if order < 0:
        raise FeatureError(f'moment order must be >= 0, got {order}')
    return [(i, n - i) for n in range(order + 1) for i in range(n, -1, -1)]


def _as_samples(xy, weights) -> tuple[np.ndarray, np.ndarray]:
    xy = np.asarray(xy, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2 or xy.shape[0] == 0 or not np.isfinite(xy).all():
        raise FeatureError(f'expected finite (N, 2) image points with N >= 1, got {xy.shape}')
    if weights is None:
        w = np.ones(xy.shape[0])
    else:
        w = np.asarray(weights, dtype=float).reshape(-1)
        if w.shape != (xy.shape[0],) or not np.isfinite(w).all():
            raise FeatureError('weights must be (N,) and finite')
    if not w.sum() > 0:
        raise FeatureError('the samples have no positive total weight')
    return xy, w


def image_moments(xy, weights=None, order: int = 2) -> ImageMoments:
    """``m_ij = Σ w x^i y^j`` up to ``order``: a region's quadrature, or a cloud if no weights."""
    xy, w = _as_samples(xy, weights)
    px = np.ones((order + 1, xy.shape[0]))
    py = np.ones((order + 1, xy.shape[0]))
    for a in range(1, order + 1):
        px[a] = px[a - 1] * xy[:, 0]
        py[a] = py[a - 1] * xy[:, 1]
    return {(i, j): float(np.dot(w, px[i] * py[j])) for (i, j) in image_moment_exponents(order)}


def _order(m: ImageMoments) -> int:
    return max(i + j for (i, j) in m)


def _get(m: ImageMoments, i: int, j: int) -> float:
    if i < 0 or j < 0:
        return 0.0
    try:
        return m[(i, j)]
    except KeyError:
        raise FeatureError(f'moment ({i}, {j}) is needed but missing '
                           '(compute higher orders)') from None


def image_centroid(m: ImageMoments) -> np.ndarray:
    """``g = (m10, m01)/m00``."""
    m00 = _get(m, 0, 0)
    if not m00 > 0:
        raise FeatureError(f'm00 must be > 0, got {m00}')
    return np.array([_get(m, 1, 0), _get(m, 0, 1)]) / m00


def central_image_moments(m: ImageMoments) -> ImageMoments:
    """``μ_ij = Σ_kl C(i,k) C(j,l) (−g_x)^(i−k) (−g_y)^(j−l) m_kl`` (thesis 2.85), same orders."""
    gx, gy = image_centroid(m)
    out = {}
    for (i, j) in image_moment_exponents(_order(m)):
        out[(i, j)] = float(sum(comb(i, k) * comb(j, q) * (-gx) ** (i - k) * (-gy) ** (j - q)
                                * m[(k, q)] for k in range(i + 1) for q in range(j + 1)))
    return out


# --------------------------------------------------------------------------- geometry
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
    U, UW, WUU = _duffy_nodes(int(n))
    a, b, c = V[0], V[1:-1], V[2:]                    # the fan's triangles (a, b_k, c_k)
    det = (b[:, 0] - a[0]) * (c[:, 1] - a[1]) - (b[:, 1] - a[1]) * (c[:, 0] - a[0])
    pts = a + U[None, ..., None] * (b - a)[:, None, None, :] \
        + UW[None, ..., None] * (c - b)[:, None, None, :]
    wts = WUU[None] * det[:, None, None]
    pts, wts = pts.reshape(-1, 2), wts.reshape(-1)
    area = wts.sum()
    if abs(area) <= 1e-300:
        raise FeatureError('the polygon has zero area')
    return pts, wts * np.sign(area)


@lru_cache(maxsize=None)
def _duffy_nodes(n: int):
    """Gauss–Legendre nodes on [0, 1]², as ``U``, ``U·W`` and the weights ``w_u w_w U``."""
    t, wt = np.polynomial.legendre.leggauss(n)
    t, wt = 0.5 * (t + 1.0), 0.5 * wt
    U, W = np.meshgrid(t, t, indexing='ij')
    WU = np.outer(wt, wt)
    out = (U, U * W, WU * U)
    for a in out:
        a.flags.writeable = False
    return out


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


def planar_polygon_moments(cP, order: int = 2) -> ImageMoments:
    """Region moments of the perspective image of a planar 3D polygon (camera frame, Z > 0)."""
    cP = np.asarray(cP, dtype=float)
    if cP.ndim != 2 or cP.shape[1] != 3 or np.any(cP[:, 2] <= 0):
        raise FeatureError('the polygon must be (N, 3) and entirely in front of the camera')
    xy = cP[:, :2] / cP[:, 2:3]
    pts, w = polygon_quadrature(xy, n=max(3, (order + 4) // 2 + 1))
    return image_moments(pts, w, order)


# --------------------------------------------------------------------------- interaction
def image_moment_interaction_matrix(m: ImageMoments, ij, n, kind: str = REGION) -> np.ndarray:
    """
    Row ``L_m_ij`` (6,) of a raw image moment, plane ``1/Z = Ax + By + C`` (Chaumette 2004).

    With ``λ = i+j+3, δ = 1`` for a region and ``λ = i+j, δ = 0`` for a cloud:
    ``v_x: −i(A m_ij + B m_{i−1,j+1} + C m_{i−1,j}) − δA m_ij``,
    ``v_y: −j(A m_{i+1,j−1} + B m_ij + C m_{i,j−1}) − δB m_ij``,
    ``v_z: λ(A m_{i+1,j} + B m_{i,j+1} + C m_ij) − δC m_ij``,
    ``ω_x: λ m_{i,j+1} + j m_{i,j−1}``, ``ω_y: −λ m_{i+1,j} − i m_{i−1,j}``,
    ``ω_z: i m_{i−1,j+1} − j m_{i+1,j−1}``.  Needs moments to order ``i+j+1``.
    """
    kind = _check_kind(kind)
    A, B, C = _as_plane(n)
    i, j = (int(x) for x in ij)
    lam, d = (i + j + 3, 1.0) if kind == REGION else (i + j, 0.0)
    mij = _get(m, i, j)
    return np.array([
        -i * (A * mij + B * _get(m, i - 1, j + 1) + C * _get(m, i - 1, j)) - d * A * mij,
        -j * (A * _get(m, i + 1, j - 1) + B * mij + C * _get(m, i, j - 1)) - d * B * mij,
        lam * (A * _get(m, i + 1, j) + B * _get(m, i, j + 1) + C * mij) - d * C * mij,
        lam * _get(m, i, j + 1) + j * _get(m, i, j - 1),
        -lam * _get(m, i + 1, j) - i * _get(m, i - 1, j),
        i * _get(m, i - 1, j + 1) - j * _get(m, i + 1, j - 1)])


def image_moments_interaction(m: ImageMoments, n, kind: str = REGION,
                              order: int | None = None) -> dict:
    """``{(i, j): L_m_ij}`` up to ``order`` (default: one below the moments' order)."""
    order = _order(m) - 1 if order is None else int(order)
    return {e: image_moment_interaction_matrix(m, e, n, kind)
            for e in image_moment_exponents(order)}


def centroid_interaction_matrix_2d(m: ImageMoments, Lm: dict) -> np.ndarray:
    """``L_g = (L_m10 − g L_m00)/m00`` (2 × 6)."""
    g = image_centroid(m)
    m00 = _get(m, 0, 0)
    return np.stack([(Lm[(1, 0)] - g[0] * Lm[(0, 0)]) / m00,
                     (Lm[(0, 1)] - g[1] * Lm[(0, 0)]) / m00])


def central_moments_interaction_chain(m: ImageMoments, Lm: dict,
                                      order: int | None = None) -> dict:
    """
    ``{(i, j): L_μ_ij}`` by the chain rule through the raw moments (regions and clouds).

    ``dμ_ij = Σ_kl C(i,k)C(j,l)(−g_x)^(i−k)(−g_y)^(j−l) dm_kl − iμ_{i−1,j} dg_x
    − jμ_{i,j−1} dg_y``.
    """
    order = max(i + j for (i, j) in Lm) if order is None else int(order)
    mu = central_image_moments(m)
    gx, gy = image_centroid(m)
    Lg = centroid_interaction_matrix_2d(m, Lm)
    out = {}
    for (i, j) in image_moment_exponents(order):
        L = sum(comb(i, k) * comb(j, q) * (-gx) ** (i - k) * (-gy) ** (j - q) * Lm[(k, q)]
                for k in range(i + 1) for q in range(j + 1))
        L = L - i * _get(mu, i - 1, j) * Lg[0] - j * _get(mu, i, j - 1) * Lg[1]
        out[(i, j)] = np.asarray(L, dtype=float)
    return out


def central_moment_interaction_matrix(m: ImageMoments, ij, n) -> np.ndarray:
    """
    Row ``L_μ_ij`` of a centred moment of a region, closed form of thesis (2.91).

    Checked as printed (the ``4n_kl`` ω terms included) against finite
    differences and the raw-moment chain rule.

    ``n_kl = μ_kl/m00``; ``v_x: −(i+1)n_xμ_ij − i n_yμ_{i−1,j+1}``,
    ``v_y: −j n_xμ_{i+1,j−1} − (j+1)n_yμ_ij``,
    ``v_z: −n_x μ_ij,ωy + n_y μ_ij,ωx + (i+j+2)n_zμ_ij``,
    ``ω_x: (i+j+3)μ_{i,j+1} + i g_xμ_{i−1,j+1} + (i+2j+3)g_yμ_ij − 4i n11μ_{i−1,j}
    − 4j n02μ_{i,j−1}``,
    ``ω_y: −(i+j+3)μ_{i+1,j} − (2i+j+3)g_xμ_ij − j g_yμ_{i+1,j−1} + 4i n20μ_{i−1,j}
    + 4j n11μ_{i,j−1}``,
    ``ω_z: iμ_{i−1,j+1} − jμ_{i+1,j−1}``.  Needs moments to order ``i+j+1``.
    """
    nx, ny, nz = _as_plane(n)
    i, j = (int(x) for x in ij)
    mu = central_image_moments(m)
    m00 = _get(m, 0, 0)
    gx, gy = image_centroid(m)
    n20, n11, n02 = mu[(2, 0)] / m00, mu[(1, 1)] / m00, mu[(0, 2)] / m00
    u = mu[(i, j)]
    wx = ((i + j + 3) * _get(mu, i, j + 1) + i * gx * _get(mu, i - 1, j + 1)
          + (i + 2 * j + 3) * gy * u - 4 * i * n11 * _get(mu, i - 1, j)
          - 4 * j * n02 * _get(mu, i, j - 1))
    wy = (-(i + j + 3) * _get(mu, i + 1, j) - (2 * i + j + 3) * gx * u
          - j * gy * _get(mu, i + 1, j - 1) + 4 * i * n20 * _get(mu, i - 1, j)
          + 4 * j * n11 * _get(mu, i, j - 1))
    return np.array([
        -(i + 1) * nx * u - i * ny * _get(mu, i - 1, j + 1),
        -j * nx * _get(mu, i + 1, j - 1) - (j + 1) * ny * u,
        -nx * wy + ny * wx + (i + j + 2) * nz * u,
        wx, wy,
        i * _get(mu, i - 1, j + 1) - j * _get(mu, i + 1, j - 1)])


def central_moments_interaction(m: ImageMoments, n, order: int = 2) -> dict:
    """``{(i, j): L_μ_ij}`` of a region by (2.91) up to ``order`` (moments to order + 1)."""
    return {e: central_moment_interaction_matrix(m, e, n) for e in image_moment_exponents(order)}


# --------------------------------------------------------------------------- invariants
def _second(m: ImageMoments) -> tuple[float, float, float]:
    mu = central_image_moments(m)
    return mu[(2, 0)], mu[(1, 1)], mu[(0, 2)]


def affine_invariant(m: ImageMoments) -> float:
    """``s = (μ20μ02 − μ11²)/m00⁴`` (thesis 2.92, [Tahri 04]) of a region."""
    a, b, c = _second(m)
    return (a * c - b * b) / _get(m, 0, 0) ** 4


def affine_invariant_interaction_matrix(m: ImageMoments, n) -> np.ndarray:
    """
    Row of (2.92) by the chain rule on (2.91) and ``L_m00``; of the form (2.93).

    ``[0, 0, s_vz, s_ωx, s_ωy, 0]`` for any orientation of the plane ``n``
    (the zeros are exact up to rounding); needs moments to order 3.
    """
    a, b, c = _second(m)
    m00 = _get(m, 0, 0)
    La = central_moment_interaction_matrix(m, (2, 0), n)
    Lb = central_moment_interaction_matrix(m, (1, 1), n)
    Lc = central_moment_interaction_matrix(m, (0, 2), n)
    L0 = image_moment_interaction_matrix(m, (0, 0), n, REGION)
    s = (a * c - b * b) / m00 ** 4
    return (c * La + a * Lc - 2.0 * b * Lb) / m00 ** 4 - 4.0 * s * L0 / m00


def scale_translation_invariant(m: ImageMoments) -> float:
    """``(μ20μ02 − μ11²)/((μ20 − μ02)² + 4μ11²)`` ([Tahri 04], quoted after thesis 2.91)."""
    a, b, c = _second(m)
    den = (a - c) ** 2 + 4.0 * b * b
    if not den > 1e-300:
        raise FeatureError('isotropic second moments: the invariant is undefined')
    return (a * c - b * b) / den


def scale_translation_invariant_interaction_matrix(m: ImageMoments, Lmu: dict) -> np.ndarray:
    """Row of :func:`scale_translation_invariant` from the centred-moment rows ``Lmu``."""
    a, b, c = _second(m)
    La, Lb, Lc = Lmu[(2, 0)], Lmu[(1, 1)], Lmu[(0, 2)]
    num, den = a * c - b * b, (a - c) ** 2 + 4.0 * b * b
    dnum = c * La + a * Lc - 2.0 * b * Lb
    dden = 2.0 * (a - c) * (La - Lc) + 8.0 * b * Lb
    return (dnum * den - num * dden) / (den * den)


class AffineMomentInvariant(Feature):
    """
    ``s = (μ20μ02 − μ11²)/m00⁴`` (thesis 2.92) of a planar region seen by a perspective camera.

    Geometry: the region as a planar 3D polygon (N, 3) in the camera frame.
    Estimates for ``L`` (2.93): ``(m, n)``, the measured moments up to order
    3 and the estimated plane ``n·P = 1``.  Thesis §2.4.3 caveats: it still
    depends on the translation along the optical axis, and its values are
    very small (poor conditioning in control).
    """

    name = 'image_moment_affine_invariant'
    cameras = frozenset({'perspective'})

    def labels(self) -> tuple[str, ...]:
        return ('affine_invariant',)

    @staticmethod
    def from_moments(m: ImageMoments) -> np.ndarray:
        """From the region's raw image moments (order >= 2)."""
        return np.array([affine_invariant(m)])

    def from_geometry(self, geometry) -> np.ndarray:
        """From the planar 3D polygon in the camera frame."""
        return self.from_moments(planar_polygon_moments(geometry, 2))

    def interaction_matrix(self, s, estimates) -> np.ndarray:
        """Thesis 2.93 (1 × 6); ``estimates = (m, n)``."""
        try:
            m, n = estimates
        except (TypeError, ValueError):
            raise FeatureError('estimates must be (moments up to order 3, n)') from None
        return affine_invariant_interaction_matrix(m, n)[None]
