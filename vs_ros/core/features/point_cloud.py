"""
Minimal decoupled feature vector for a cloud of points (thesis §3.2.2, eq. 3.4).

``s_n = (r, d_a, d_b, ζ)`` from the spherical images ``p_is`` of ``N ≥ 3``
points (the thesis uses four, ``P0 … P3``):

* ``r = √(1 − (2‖g‖ − 1)²)`` with ``g = (1/N) Σ p_is`` the plain mean of the
  unit vectors (thesis §3.2.2, after 2.104; not a cap centroid);
* ``d_ij = ‖p_is − p_js‖`` for two configurable pairs (thesis: ``d01``,
  ``d02``; scenario C1 needs ``d23`` instead of ``d02``, digest §4.2);
* ``ζ = θu(V V*ᵀ)`` from a configurable pair ``(i, j)`` (thesis 2.21 with
  ``p_1s, p_2s := p_is, p_js``; the thesis does not say which pair; the
  default ``(0, 1)`` follows the digest's re-simulation).

``r`` and the distances are rotation invariants, so ``L`` is block lower
triangular: ``[[L_v, 0], [L_ω⁻(ζ) L_ωv, −L_ω⁻(ζ)]]`` (3.4 with the exact
ζ rows of digest §8.1; ``L_ω⁻ = I3`` at the goal).  Estimates: the
estimated points ``cP̂_i = ‖cP̂_i‖ p_is`` ``(N, 3)``.

**Ambiguity.**  ``r``, every ``d_ij`` and ``ζ`` are unchanged when the
spherical image is reflected in the plane through the centre and the two
frame points, so ``s = s*`` does not imply the goal pose: in scenario C1
with ``d02`` the servo ends at such a mirror configuration, 0.62 m / 2.8 rad
from the goal, after passing close to a singular ``L_v``; with ``d23`` it
stays well conditioned and converges (tests reproduce both).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .base import Feature, FeatureError, SingularConfiguration
from .point_pairs import (_split_estimates, distance_py, distance_row_py,
                          distance_translation_rows, dot3, orientation_frame,
                          orientation_translation_matrix, orientation_translation_py, projector,
                          unit_py, zeta_py, zeta_rows_py)
from .points import (as_unit_vectors, lift_image_points, SINGULAR_TOLERANCE,
                     spherical_projection)
from ..geometry.se3 import L_omega_minus, log_so3
from ..geometry.vectors import row_norms


def _check_pair(pair, n: int) -> tuple[int, int]:
    try:
        i, j = (int(k) for k in pair)
    except (TypeError, ValueError):
        raise ValueError(f'a point pair must be two indices, got {pair!r}') from None
    if not (0 <= i < n and 0 <= j < n) or i == j:
        raise ValueError(f'invalid point pair {pair!r} for {n} points')
    return i, j


def _mean_and_norm_py(points) -> tuple[list, float]:
    """``g = (1/N) Σ p_i`` and ``‖g‖`` of 3-tuples in plain Python."""
    n = len(points)
    g = [sum(q[k] for q in points) / n for k in range(3)]
    return g, math.sqrt(dot3(g, g))


class PointCloudDecoupled(Feature):
    """``s_n = (r, d_a, d_b, ζx, ζy, ζz)`` of thesis §3.2.2 with its matrix (3.4)."""

    name = 'point_cloud_decoupled'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def __init__(self, n_points: int = 4,
                 distance_pairs: Sequence[Sequence[int]] = ((0, 1), (0, 2)),
                 frame_pair: Sequence[int] = (0, 1), V_star: np.ndarray | None = None):
        """Choose the number of points, the two distance pairs and the pair that builds ``V``."""
        n_points = int(n_points)
        if n_points < 3:
            raise ValueError(f'the decoupled vector needs at least 3 points, got {n_points}')
        self.n_points = n_points
        pairs = [_check_pair(p, n_points) for p in distance_pairs]
        if len(pairs) != 2 or len({tuple(sorted(p)) for p in pairs}) != 2:
            raise ValueError(f'need two different distance pairs, got {distance_pairs!r}')
        self.distance_pairs = tuple(pairs)
        self.frame_pair = _check_pair(frame_pair, n_points)
        self.V_star = None if V_star is None else np.asarray(V_star, dtype=float)
        self._ia = np.array([p[0] for p in pairs])
        self._ib = np.array([p[1] for p in pairs])

    def labels(self) -> tuple[str, ...]:
        """``(r, dij, dkl, zeta_x, zeta_y, zeta_z)``."""
        d = tuple(f'd{i}{j}' for i, j in self.distance_pairs)
        return ('r',) + d + ('zeta_x', 'zeta_y', 'zeta_z')

    # --- values -------------------------------------------------------------------
    def frame(self, ps: np.ndarray) -> np.ndarray:
        """``V`` (thesis 2.21) from the frame pair of the unit vectors ``(N, 3)``."""
        ps = as_unit_vectors(ps, self.n_points)
        i, j = self.frame_pair
        return orientation_frame(ps[i], ps[j])[0]

    def set_desired(self, P_star: np.ndarray) -> np.ndarray:
        """Store ``V*`` from the desired points ``c*P`` ``(N, 3)``; return ``s*`` (``ζ* = 0``)."""
        return self.set_desired_from_sphere(spherical_projection(P_star, self.n_points))

    def set_desired_from_sphere(self, ps_star: np.ndarray) -> np.ndarray:
        """Store ``V*`` from desired unit vectors ``(N, 3)``; return ``s*``."""
        self.V_star = self.frame(ps_star)
        return self.from_sphere(ps_star)

    def translation_features(self, ps: np.ndarray) -> np.ndarray:
        """``s_nt = (r, d_a, d_b)`` (rotation invariants) from unit vectors ``(N, 3)``."""
        ps = as_unit_vectors(ps, self.n_points)
        g = ps.mean(axis=0)
        ng = math.sqrt(g.dot(g))
        r = np.sqrt(max(0.0, 1.0 - (2.0 * ng - 1.0) ** 2))
        d = row_norms(ps[self._ia] - ps[self._ib])
        return np.concatenate([[r], d])

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """``s_n`` from unit vectors ``(N, 3)``; needs ``V*`` (see :meth:`set_desired`)."""
        if self.V_star is None:
            raise FeatureError(f'{self.name}: set the desired frame V* first (set_desired)')
        ps = as_unit_vectors(ps, self.n_points)
        # (frame and translation_features normalise ps again, which can move the last bit:
        # kept, as the committed reproduction report's ill-conditioned rows depend on it)
        zeta = log_so3(self.frame(ps) @ self.V_star.T)
        return np.concatenate([self.translation_features(ps), zeta])

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """``s_n`` from the points ``cP`` ``(N, 3)`` in the camera frame."""
        return self.from_sphere(spherical_projection(P, self.n_points))

    def from_image(self, m: np.ndarray, camera) -> np.ndarray:
        """``s_n`` from metric image points ``(N, 2)`` lifted by ``camera``."""
        return self.from_sphere(lift_image_points(self, m, camera))

    # --- interaction matrix ---------------------------------------------------------
    def blocks(self, P_hat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """
        ``(L_v, L_ωv)`` of thesis 3.4 at the estimated points ``(N, 3)``.

        ``L_r = (2/N)(2‖g‖ − 1)/(r‖g‖) gᵀ Σ_i Γ_pis/‖cP_i‖`` (the thesis's
        ``1/(2r‖g‖)`` for ``N = 4``), the distance rows of 2.19 and ``L_ωv`` of 2.22.
        """
        ps, inv_n = _split_estimates(P_hat, self.n_points)
        g = ps.mean(axis=0)
        ng = math.sqrt(g.dot(g))
        r2 = 1.0 - (2.0 * ng - 1.0) ** 2
        if r2 < SINGULAR_TOLERANCE or ng < SINGULAR_TOLERANCE:
            raise SingularConfiguration('L_r is singular: r = 0 (all rays coincide or ‖g‖ = 0)')
        r = np.sqrt(r2)
        S = np.einsum('n,nij->ij', inv_n, projector(ps))
        L_v = np.empty((3, 3))
        L_v[0] = (2.0 / self.n_points) * (2.0 * ng - 1.0) / (r * ng) * (g @ S)
        L_v[1:] = distance_translation_rows(ps[self._ia], ps[self._ib],
                                            inv_n[self._ia], inv_n[self._ib])
        i, j = self.frame_pair
        return L_v, orientation_translation_matrix(ps[i], ps[j], inv_n[i], inv_n[j])

    def value_rows_py(self, ps, P_hat) -> tuple[list, list] | None:
        """
        ``s_n`` and the rows of 3.4 as flat lists, in plain Python (the nodes' every frame).

        ``ps``: the measured unit vectors (3-tuples); ``P_hat``: the estimated points.
        :meth:`from_sphere` then :meth:`interaction_matrix` with the same formulas; None
        where they would raise (no ``V*``, a singular frame or ``L_r``, coincident points,
        a bad estimate).
        """
        if self.V_star is None:
            return None
        us = [unit_py(p) for p in ps]
        hs = [unit_py(P) for P in P_hat]
        if None in us or None in hs:
            return None
        n = self.n_points
        i, j = self.frame_pair
        p = [u[0] for u in us]
        zeta = zeta_py(p[i], p[j], self.V_star.tolist())
        if zeta is None:
            return None
        g, ng = _mean_and_norm_py(p)
        s = [math.sqrt(max(0.0, 1.0 - (2.0 * ng - 1.0) ** 2))]
        s += [distance_py(p[a], p[b]) for a, b in self.distance_pairs]
        s += zeta
        # the matrix at the estimated points (blocks(), then 3.4)
        e = [h[0] for h in hs]
        inv = [h[1] for h in hs]
        g, ng = _mean_and_norm_py(e)
        r2 = 1.0 - (2.0 * ng - 1.0) ** 2
        if r2 < SINGULAR_TOLERANCE or ng < SINGULAR_TOLERANCE:
            return None
        coef = (2.0 / n) * (2.0 * ng - 1.0) / (math.sqrt(r2) * ng)
        w = [0.0, 0.0, 0.0]                          # gᵀ Σ Γ_pi/‖cP_i‖
        for q, iv in zip(e, inv):
            gq = dot3(g, q)
            for k in range(3):
                w[k] += iv * (g[k] - gq * q[k])
        rows = [coef * w[0], coef * w[1], coef * w[2], 0.0, 0.0, 0.0]
        for a, b in self.distance_pairs:
            drow = distance_row_py(e[a], e[b], inv[a], inv[b])
            if drow is None:
                return None
            rows += drow + [0.0, 0.0, 0.0]
        L_wv = orientation_translation_py(e[i], e[j], inv[i], inv[j])
        if L_wv is None:
            return None
        return s, rows + zeta_rows_py(zeta, L_wv)

    def interaction_matrix(self, s: np.ndarray, P_hat: np.ndarray) -> np.ndarray:
        """Thesis 3.4, exact ζ rows: ``[[L_v, 0], [Lω⁻ L_ωv, −Lω⁻]]``, ``Lω⁻ = L_ω⁻(ζ)``."""
        s = np.asarray(s, dtype=float)
        if s.shape != (6,) or not np.isfinite(s).all():
            raise FeatureError(f'{self.name}: expected finite s of shape (6,), got {s.shape}')
        L_v, L_wv = self.blocks(P_hat)
        Lm = L_omega_minus(s[3:])
        L = np.zeros((6, 6))
        L[:3, :3] = L_v
        L[3:, :3] = Lm @ L_wv
        L[3:, 3:] = -Lm
        return L
