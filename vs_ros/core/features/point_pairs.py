"""
Two-point features (thesis §2.1.1 "cas de deux points", §2.1.3, App. A.2).

Classical, from the perspective image ``p_i = (x_i, y_i)`` (estimates: depths
``(Z1, Z2)``):

* :class:`PointPairXY`: ``s3 = (x1, y1, x2, y2)`` (2.4).
* :class:`PointPairSegment`: ``s4 = (g_x, g_y, l, α)`` (2.5–2.6).
* :class:`PointPairSegmentNormalised`: ``s5 = (g_x/l, g_y/l, 1/l, α)``.

Spherical, from the unit vectors ``p_1s, p_2s`` (any central camera;
estimates: the estimated points ``cP̂_i = ‖cP̂_i‖ p_is``, shape ``(2, 3)``, see
:func:`~vs_ros.core.features.points.estimated_points`):

* :class:`PointPairDistance`: ``d12 = ‖p_1s − p_2s‖``, rotation invariant (2.17–2.19).
* :class:`PointPairOrientation`: ``ζ = θu(V V*ᵀ)``, ``V = [v1 v2 v3]`` (2.20–2.22).
"""

from __future__ import annotations

import math

import numpy as np

from .base import Feature, FeatureError, SingularConfiguration
from .points import (as_distances, as_points, as_unit_vectors, PointsXY, SINGULAR_TOLERANCE,
                     spherical_projection)
from ..geometry.se3 import L_omega_minus, L_omega_minus_py, log_so3, log_so3_py
from ..geometry.vectors import cross, row_norms

_EYE = np.eye(3)


class PointPairXY(PointsXY):
    """``s3 = (x1, y1, x2, y2)``: two stacked perspective points (thesis 2.4)."""

    name = 'point_pair_xy'

    def __init__(self):
        """Two points."""
        super().__init__(2)


def _check_pair_image(m: np.ndarray) -> np.ndarray:
    m = np.asarray(m, dtype=float)
    if m.shape != (2, 2) or not np.isfinite(m).all():
        raise FeatureError(f'expected finite (2, 2) image points, got shape {m.shape}')
    return m


def _perspective_pair(P: np.ndarray) -> np.ndarray:
    P = as_points(P, 2)
    if np.any(P[:, 2] <= 0):
        raise FeatureError('a point is behind the camera (Z <= 0)')
    return P[:, :2] / P[:, 2:3]


class PointPairSegment(Feature):
    """
    ``s4 = (g_x, g_y, l, α)``: midpoint, length and orientation of the image segment.

    ``g = (p1 + p2)/2``, ``l = ‖p1 − p2‖``, ``α = atan2(p1y − p2y, p1x − p2x)``
    (thesis 2.5, atan2 form).  Singular at ``l = 0``.
    """

    name = 'point_pair_segment'
    cameras = frozenset({'perspective'})

    def labels(self) -> tuple[str, ...]:
        """``(gx, gy, l, alpha)``."""
        return ('gx', 'gy', 'l', 'alpha')

    def angular(self) -> np.ndarray:
        """α is an angle."""
        return np.array([False, False, False, True])

    def from_xy(self, m: np.ndarray) -> np.ndarray:
        """``s4`` from the two normalised perspective points ``(2, 2)`` (thesis 2.5)."""
        m = _check_pair_image(m)
        d = m[0] - m[1]
        length = float(np.hypot(d[0], d[1]))
        if length < SINGULAR_TOLERANCE:
            raise SingularConfiguration('segment of zero length: α undefined')
        g = 0.5 * (m[0] + m[1])
        return np.array([g[0], g[1], length, np.arctan2(d[1], d[0])])

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """``s4`` from the two points ``cP`` ``(2, 3)`` (``Z > 0``)."""
        return self.from_xy(_perspective_pair(P))

    def from_image(self, m: np.ndarray, camera=None) -> np.ndarray:
        """``s4`` from measured metric perspective image points ``(2, 2)``."""
        if camera is not None and camera.name not in self.cameras:
            raise FeatureError(f'{self.name} does not support camera model {camera.name!r}')
        return self.from_xy(m)

    def to_xy(self, s: np.ndarray) -> np.ndarray:
        """Return the two image points back from ``s4``: ``p1,2 = g ± (l/2)(cos α, sin α)``."""
        s = self._check_s(s)
        h = 0.5 * s[2] * np.array([np.cos(s[3]), np.sin(s[3])])
        return np.array([s[:2] + h, s[:2] - h])

    def _check_s(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if s.shape != (4,) or not np.isfinite(s).all():
            raise FeatureError(f'{self.name}: expected finite s of shape (4,), got {s.shape}')
        return s

    def interaction_matrix(self, s: np.ndarray, Z) -> np.ndarray:
        """
        Thesis 2.6 (rows read row-major from the printed 3×2 blocks, λ2 with its ½).

        ``λ1 = (Z1 − Z2)/(Z1 Z2)``, ``λ2 = (Z1 + Z2)/(2 Z1 Z2)`` (digest §3.1 fix);
        ``Z = (Z1, Z2)`` the depths of the points in the order of ``α``.
        """
        gx, gy, ln, a = self._check_s(s)
        if ln < SINGULAR_TOLERANCE:
            raise SingularConfiguration('L of the segment is singular at l = 0')
        z1, z2 = as_distances(Z, 2)
        l1 = (z1 - z2) / (z1 * z2)
        l2 = (z1 + z2) / (2.0 * z1 * z2)
        c, si = np.cos(a), np.sin(a)
        return np.array([
            [-l2, 0.0, l2 * gx - l1 * ln * c / 4, gx * gy + ln * ln * c * si / 4,
             -(1 + gx * gx + ln * ln * c * c / 4), gy],
            [0.0, -l2, l2 * gy - l1 * ln * si / 4, 1 + gy * gy + ln * ln * si * si / 4,
             -gx * gy - ln * ln * c * si / 4, -gx],
            [l1 * c, l1 * si, l2 * ln - l1 * (gx * c + gy * si),
             ln * (gx * c * si + gy * (1 + si * si)), -ln * (gx * (1 + c * c) + gy * c * si),
             0.0],
            [-l1 * si / ln, l1 * c / ln, l1 * (gx * si - gy * c) / ln,
             -gx * si * si + gy * c * si, gx * c * si - gy * c * c, -1.0]])

    def value_rows_py(self, m: list, Z: list) -> tuple[list, list] | None:
        """
        ``s4`` and the rows of 2.6 as flat lists from ``[x1, y1, x2, y2]`` and ``(Z1, Z2)``.

        :meth:`from_xy` then :meth:`interaction_matrix` in plain Python (the nodes'
        every frame); None where they would raise (l = 0, a depth not finite and > 0).
        """
        x1, y1, x2, y2 = m
        dx, dy = x1 - x2, y1 - y2
        ln = math.hypot(dx, dy)
        z1, z2 = Z
        if not (ln >= SINGULAR_TOLERANCE and 0.0 < z1 < math.inf and 0.0 < z2 < math.inf):
            return None
        gx, gy, a = 0.5 * (x1 + x2), 0.5 * (y1 + y2), math.atan2(dy, dx)
        l1 = (z1 - z2) / (z1 * z2)
        l2 = (z1 + z2) / (2.0 * z1 * z2)
        c, si = math.cos(a), math.sin(a)
        rows = [-l2, 0.0, l2 * gx - l1 * ln * c / 4, gx * gy + ln * ln * c * si / 4,
                -(1 + gx * gx + ln * ln * c * c / 4), gy,
                0.0, -l2, l2 * gy - l1 * ln * si / 4, 1 + gy * gy + ln * ln * si * si / 4,
                -gx * gy - ln * ln * c * si / 4, -gx,
                l1 * c, l1 * si, l2 * ln - l1 * (gx * c + gy * si),
                ln * (gx * c * si + gy * (1 + si * si)), -ln * (gx * (1 + c * c) + gy * c * si),
                0.0,
                -l1 * si / ln, l1 * c / ln, l1 * (gx * si - gy * c) / ln,
                -gx * si * si + gy * c * si, gx * c * si - gy * c * c, -1.0]
        return [gx, gy, ln, a], rows


class PointPairSegmentNormalised(PointPairSegment):
    """
    ``s5 = (g_x/l, g_y/l, 1/l, α)``: :class:`PointPairSegment` normalised by ``l``.

    The thesis gives no matrix; here ``L_s5 = (∂s5/∂s4) L_s4`` (chain rule on 2.6).
    """

    name = 'point_pair_segment_normalised'

    def labels(self) -> tuple[str, ...]:
        """``(gx/l, gy/l, 1/l, alpha)``."""
        return ('gx_l', 'gy_l', 'inv_l', 'alpha')

    @staticmethod
    def from_s4(s4: np.ndarray) -> np.ndarray:
        """``s5`` from ``s4``."""
        gx, gy, ln, a = s4
        return np.array([gx / ln, gy / ln, 1.0 / ln, a])

    @staticmethod
    def to_s4(s5: np.ndarray) -> np.ndarray:
        """``s4`` from ``s5``."""
        if s5[2] < SINGULAR_TOLERANCE:
            raise SingularConfiguration('1/l must be > 0')
        ln = 1.0 / s5[2]
        return np.array([s5[0] * ln, s5[1] * ln, ln, s5[3]])

    def from_xy(self, m: np.ndarray) -> np.ndarray:
        """``s5`` from the two normalised perspective points ``(2, 2)``."""
        return self.from_s4(super().from_xy(m))

    def to_xy(self, s: np.ndarray) -> np.ndarray:
        """Return the two image points back from ``s5``."""
        return super().to_xy(self.to_s4(self._check_s(s)))

    def interaction_matrix(self, s: np.ndarray, Z) -> np.ndarray:
        """``L_s5 = J L_s4``, ``J = ∂(g_x/l, g_y/l, 1/l, α)/∂(g_x, g_y, l, α)``."""
        s4 = self.to_s4(self._check_s(s))
        gx, gy, ln, _ = s4
        J = np.array([[1 / ln, 0, -gx / ln ** 2, 0],
                      [0, 1 / ln, -gy / ln ** 2, 0],
                      [0, 0, -1 / ln ** 2, 0],
                      [0, 0, 0, 1.0]])
        return J @ super().interaction_matrix(s4, Z)

    def value_rows_py(self, m: list, Z: list) -> tuple[list, list] | None:
        """``s5`` and the rows of ``J L_s4`` as flat lists (see the parent's method)."""
        out = super().value_rows_py(m, Z)
        if out is None:
            return None
        (gx, gy, ln, a), r = out
        il = 1.0 / ln
        # J = [[1/l, 0, −gx/l², 0], [0, 1/l, −gy/l², 0], [0, 0, −1/l², 0], [0, 0, 0, 1]]
        jx, jy, jl = -gx / ln ** 2, -gy / ln ** 2, -1 / ln ** 2
        rows = [il * r[j] + jx * r[12 + j] for j in range(6)]
        rows += [il * r[6 + j] + jy * r[12 + j] for j in range(6)]
        rows += [jl * r[12 + j] for j in range(6)]
        rows += r[18:]
        return [gx / ln, gy / ln, 1.0 / ln, a], rows


# --------------------------------------------------------------------------
# spherical two-point features
# --------------------------------------------------------------------------
def _split_estimates(P_hat, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Directions and inverse distances of estimated points ``(n, 3)``."""
    P_hat = as_points(P_hat, n)
    dist = row_norms(P_hat)
    as_distances(dist, n)
    return P_hat / dist[:, None], 1.0 / dist


def projector(p: np.ndarray) -> np.ndarray:
    """``Γ_p = I3 − p pᵀ`` for ``(..., 3)`` unit vectors."""
    return _EYE - p[..., :, None] * p[..., None, :]


def distance_translation_rows(pa: np.ndarray, pb: np.ndarray, inv_na, inv_nb) -> np.ndarray:
    """
    Return the translation part of ``L_dab`` (thesis 2.19), vectorised over ``(K, 3)`` pairs.

    ``−(1/d)(p_a − p_b)ᵀ(Γ_pa/‖cP_a‖ − Γ_pb/‖cP_b‖)``; the rotation part is 0.
    """
    diff = pa - pb
    d = row_norms(diff)
    if np.any(d < SINGULAR_TOLERANCE):
        raise SingularConfiguration('two points have the same spherical image (d = 0)')
    G = (np.asarray(inv_na)[..., None, None] * projector(pa)
         - np.asarray(inv_nb)[..., None, None] * projector(pb))
    return -np.einsum('...i,...ij->...j', diff, G) / d[..., None]


def orientation_frame(p1s: np.ndarray, p2s: np.ndarray) -> tuple[np.ndarray, float]:
    """
    ``V = [v1 v2 v3]`` and ``‖u‖`` from two unit vectors (thesis 2.21).

    ``v1 = p_1s``, ``u = Γ_p1s(p_2s − p_1s)``, ``v2 = u/‖u‖``, ``v3 = v1 × v2``;
    singular when ``p_2s = ±p_1s``.
    """
    u = p2s - p1s * float(p1s @ p2s)
    nu = math.sqrt(u.dot(u))
    if nu < SINGULAR_TOLERANCE:
        raise SingularConfiguration('p1s and p2s are (anti)parallel: the frame V is undefined')
    v2 = u / nu
    return np.column_stack([p1s, v2, cross(p1s, v2)]), nu


def orientation_translation_matrix(p1s: np.ndarray, p2s: np.ndarray, inv_n1: float,
                                   inv_n2: float) -> np.ndarray:
    """
    ``L_ωv`` of thesis 2.22 (``‖cp_i‖`` read as ``‖cP_i‖``, digest §8.2).

    ``L_ωv = (1/‖u‖) v1 v3ᵀ M + (1/‖cP1‖)(v2 v3ᵀ − v3 v2ᵀ)`` with
    ``M = −Γ_p1s Γ_p2s/‖cP2‖ + ((p_1sᵀp_2s) I3 + p_1s p_2sᵀ) Γ_p1s/‖cP1‖`` (A.22).
    """
    V, nu = orientation_frame(p1s, p2s)
    v1, v2, v3 = V.T
    G1, G2 = projector(p1s), projector(p2s)
    M = -inv_n2 * G1 @ G2 + inv_n1 * (float(p1s @ p2s) * _EYE + np.outer(p1s, p2s)) @ G1
    return np.outer(v1, v3 @ M) / nu + inv_n1 * (np.outer(v2, v3) - np.outer(v3, v2))


# --- the same in plain Python, for the nodes' few points per frame (3-tuples, lists) ------
def dot3(a, b) -> float:
    """Return ``a · b`` of two 3-tuples, in plain Python."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def distance_py(a, b) -> float:
    """Return ``‖a − b‖`` of two 3-tuples, in plain Python."""
    d = (a[0] - b[0], a[1] - b[1], a[2] - b[2])
    return math.sqrt(dot3(d, d))


def unit_py(p) -> tuple | None:
    """``p/‖p‖`` and ``1/‖p‖`` of a 3-tuple, or None unless ``0 < ‖p‖ < ∞``."""
    n = math.sqrt(dot3(p, p))
    if not 0.0 < n < math.inf:
        return None
    return (p[0] / n, p[1] / n, p[2] / n), 1.0 / n


def orientation_frame_py(p1, p2):
    """:func:`orientation_frame` in plain Python: ``(v1, v2, v3, ‖u‖)``, or None if singular."""
    c = dot3(p1, p2)
    u = (p2[0] - p1[0] * c, p2[1] - p1[1] * c, p2[2] - p1[2] * c)
    nu = math.sqrt(dot3(u, u))
    if nu < SINGULAR_TOLERANCE:
        return None
    v2 = (u[0] / nu, u[1] / nu, u[2] / nu)
    v3 = (p1[1] * v2[2] - p1[2] * v2[1], p1[2] * v2[0] - p1[0] * v2[2],
          p1[0] * v2[1] - p1[1] * v2[0])
    return p1, v2, v3, nu


def zeta_py(p1, p2, V_star) -> tuple | None:
    """``ζ = θu(V V*ᵀ)`` (2.20–2.21) in plain Python (``V_star``: rows); None if singular."""
    f = orientation_frame_py(p1, p2)
    if f is None:
        return None
    v1, v2, v3, _ = f
    R = [[v1[i] * V_star[j][0] + v2[i] * V_star[j][1] + v3[i] * V_star[j][2]
          for j in range(3)] for i in range(3)]
    return log_so3_py(R)


def distance_row_py(pa, pb, inv_na: float, inv_nb: float) -> list | None:
    """Return the translation part of 2.19 in plain Python (:func:`distance_translation_rows`)."""
    diff = (pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2])
    d = math.sqrt(dot3(diff, diff))
    if d < SINGULAR_TOLERANCE:
        return None
    da, db = dot3(diff, pa), dot3(diff, pb)          # diffᵀΓ_p = diff − (diff·p) pᵀ
    return [-(inv_na * (diff[j] - da * pa[j]) - inv_nb * (diff[j] - db * pb[j])) / d
            for j in range(3)]


def orientation_translation_py(p1, p2, inv_n1: float, inv_n2: float) -> list | None:
    """:func:`orientation_translation_matrix` (2.22, A.22) in plain Python: 3 rows, or None."""
    f = orientation_frame_py(p1, p2)
    if f is None:
        return None
    v1, v2, v3, nu = f
    c = dot3(p1, p2)
    # w = v3ᵀ M, M = −Γ1 Γ2/‖cP2‖ + ((p1·p2) I + p1 p2ᵀ) Γ1/‖cP1‖, Γ = I − p pᵀ
    a3 = dot3(v3, p1)
    a = [v3[j] - a3 * p1[j] for j in range(3)]                       # v3ᵀ Γ1
    ap2 = dot3(a, p2)
    b = [c * v3[j] + a3 * p2[j] for j in range(3)]                   # v3ᵀ (c I + p1 p2ᵀ)
    bp1 = dot3(b, p1)
    w = [-inv_n2 * (a[j] - ap2 * p2[j]) + inv_n1 * (b[j] - bp1 * p1[j]) for j in range(3)]
    return [[v1[i] * w[j] / nu + inv_n1 * (v2[i] * v3[j] - v3[i] * v2[j]) for j in range(3)]
            for i in range(3)]


def zeta_rows_py(zeta, L_wv) -> list:
    """Return the rows of ``L_ω⁻(ζ)[L_ωv, −I3]`` (:func:`zeta_interaction_matrix`), flat."""
    Lm = L_omega_minus_py(zeta)
    rows = []
    for i in range(3):
        li = Lm[i]
        rows += [li[0] * L_wv[0][j] + li[1] * L_wv[1][j] + li[2] * L_wv[2][j]
                 for j in range(3)]
        rows += (-li[0], -li[1], -li[2])
    return rows


def zeta_interaction_matrix(zeta: np.ndarray, L_wv: np.ndarray) -> np.ndarray:
    """
    Exact ``L_ζ = L_ω⁻(ζ)·[L_ωv, −I3]`` (thesis 2.20 / A.25 corrected, digest §8.1).

    The printed ``[L_ωv, −I3]`` is the rate ``[V̇Vᵀ]^∨`` (A.8) and equals
    ``L_ζ`` only at ``ζ = 0``; ``ζ = θu(V V*ᵀ)`` is left-multiplied, hence
    the minus-sign Jacobian ``L_ω⁻``.
    """
    return L_omega_minus(zeta) @ np.hstack([L_wv, -_EYE])


class _SphericalPair(Feature):
    """Shared geometry/image paths of the spherical two-point features."""

    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """``s`` from the two points ``cP`` ``(2, 3)`` in the camera frame."""
        return self.from_sphere(spherical_projection(P, 2))

    def from_image(self, m: np.ndarray, camera) -> np.ndarray:
        """``s`` from two metric image points ``(2, 2)`` lifted by ``camera``."""
        m = _check_pair_image(m)
        if camera.name not in self.cameras:
            raise FeatureError(f'{self.name} does not support camera model {camera.name!r}')
        return self.from_sphere(camera.lift_metric(m))

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """``s`` from the two unit vectors ``(2, 3)``."""
        raise NotImplementedError


class PointPairDistance(_SphericalPair):
    """``d12 = ‖p_1s − p_2s‖``, invariant to camera rotations (thesis 2.17–2.19)."""

    name = 'point_pair_distance'

    def labels(self) -> tuple[str, ...]:
        """``(d12,)``."""
        return ('d12',)

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """Thesis 2.17."""
        ps = as_unit_vectors(ps, 2)
        return np.array([np.linalg.norm(ps[0] - ps[1])])

    def interaction_matrix(self, s: np.ndarray, P_hat: np.ndarray) -> np.ndarray:
        """Thesis 2.19 at the estimated points ``cP̂`` ``(2, 3)`` (directions + distances)."""
        s = np.asarray(s, dtype=float)
        if s.shape != (1,) or not np.isfinite(s).all():
            raise FeatureError(f'{self.name}: expected s of shape (1,), got {s.shape}')
        ps, inv_n = _split_estimates(P_hat, 2)
        L = np.zeros((1, 6))
        L[0, :3] = distance_translation_rows(ps[0], ps[1], inv_n[0], inv_n[1])
        return L


class PointPairOrientation(_SphericalPair):
    """
    ``ζ = θu(V V*ᵀ)`` of the frame ``V`` built on two spherical points (thesis 2.20–2.22).

    The family holds the desired frame ``V*`` (set it with :meth:`set_desired`
    from the desired configuration); then ``ζ* = 0``.  ``ζ`` is tied to ``ω``
    by ``−L_ω⁻(ζ)`` (``−I3`` at the goal), ideal to control the rotation.
    """

    name = 'point_pair_orientation'

    def __init__(self, V_star: np.ndarray | None = None):
        """Optionally start with a known desired frame ``V*`` (3×3 rotation)."""
        self.V_star = None
        if V_star is not None:
            V_star = np.asarray(V_star, dtype=float)
            if V_star.shape != (3, 3) or not np.allclose(V_star.T @ V_star, _EYE, atol=1e-9):
                raise ValueError('V_star must be a 3×3 rotation matrix')
            self.V_star = V_star

    def labels(self) -> tuple[str, ...]:
        """``(zeta_x, zeta_y, zeta_z)``."""
        return ('zeta_x', 'zeta_y', 'zeta_z')

    def frame(self, ps: np.ndarray) -> np.ndarray:
        """``V`` from the two unit vectors (thesis 2.21)."""
        ps = as_unit_vectors(ps, 2)
        return orientation_frame(ps[0], ps[1])[0]

    def set_desired(self, P_star: np.ndarray) -> np.ndarray:
        """Store ``V*`` from the desired points ``c*P`` ``(2, 3)``; return ``ζ* = 0``."""
        return self.set_desired_from_sphere(spherical_projection(P_star, 2))

    def set_desired_from_sphere(self, ps_star: np.ndarray) -> np.ndarray:
        """Store ``V*`` from the desired unit vectors ``(2, 3)``; return ``ζ* = 0``."""
        self.V_star = self.frame(ps_star)
        return np.zeros(3)

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """``ζ = θu(V V*ᵀ)`` (robust near θ = π)."""
        if self.V_star is None:
            raise FeatureError(f'{self.name}: set the desired frame V* first (set_desired)')
        return log_so3(self.frame(ps) @ self.V_star.T)

    def interaction_matrix(self, s: np.ndarray, P_hat: np.ndarray) -> np.ndarray:
        """Exact ``L_ω⁻(ζ)[L_ωv, −I3]`` (2.20, 2.22, digest §8.1) at the estimated points."""
        s = np.asarray(s, dtype=float)
        if s.shape != (3,) or not np.isfinite(s).all():
            raise FeatureError(f'{self.name}: expected s of shape (3,), got {s.shape}')
        ps, inv_n = _split_estimates(P_hat, 2)
        return zeta_interaction_matrix(
            s, orientation_translation_matrix(ps[0], ps[1], inv_n[0], inv_n[1]))
