"""
Image-point features (thesis §2.1).

* :class:`PointsXY`: ``s1 = (x, y)``, normalised perspective coordinates (2.1).
* :class:`PointsCatadioptric`: ``s1`` in the unified-model image, parameter ξ (2.2).
* :class:`PointsCylindrical`: ``s2 = (ρ, θ)`` of the perspective image (2.3).
* :class:`PointsSphere`: the unit vector ``p_s`` itself (2.11).
* :class:`PointsSphericalCartesian`: ``s_n1 = (φx, φy)`` (2.12–2.13).
* :class:`PointsSpherical`: ``s_n2 = (φ, θ)`` (2.14–2.15).

The spherical families are computed from unit vectors ``p_s`` (lifted image
points, 2.16), which makes them camera-agnostic; their estimates are the
distances ``‖cP‖`` (see :func:`distance_from_depth_guess` for the thesis's
constant-depth variant).
"""

from __future__ import annotations

import math

import numpy as np

from .base import Feature, FeatureError, SingularConfiguration
from ..geometry.se3 import skew
from ..geometry.vectors import row_norms

_isfinite = math.isfinite
_INF = math.inf
#: PointsXY builds L in plain Python up to this many points (fewer calls than numpy)
_PY_POINTS = 8


def _as_points(P: np.ndarray, n: int | None) -> np.ndarray:
    """Validate finite ``(N, 3)`` points (``N = n`` if given)."""
    P = np.asarray(P, dtype=float)
    if P.ndim != 2 or P.shape[1] != 3:
        raise FeatureError(f'expected (N, 3) points, got shape {P.shape}')
    if n is not None and P.shape[0] != n:
        raise FeatureError(f'expected {n} points, got {P.shape[0]}')
    if not np.isfinite(P).all():
        raise FeatureError('points contain NaN or inf')
    return P


class PointsXY(Feature):
    """``s = (x1, y1, …, xN, yN)``, ``x = X/Z``, ``y = Y/Z`` (thesis 2.1)."""

    name = 'point_xy'
    cameras = frozenset({'perspective'})

    def __init__(self, n_points: int):
        """Family of ``n_points`` points."""
        if int(n_points) < 1:
            raise ValueError(f'n_points must be >= 1, got {n_points}')
        self.n_points = int(n_points)

    def labels(self) -> tuple[str, ...]:
        """``(x0, y0, x1, y1, …)`` (built once: the nodes ask every frame)."""
        lab = self.__dict__.get('_labels')
        if lab is None or len(lab) != 2 * self.n_points:
            lab = self._labels = tuple(f'{c}{i}' for i in range(self.n_points)
                                       for c in ('x', 'y'))
        return lab

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """``s`` from points ``cP`` (N, 3) in the camera frame; needs ``Z > 0``."""
        P = _as_points(P, self.n_points)
        if np.any(P[:, 2] <= 0):
            raise FeatureError('a point is behind the camera (Z <= 0)')
        return (P[:, :2] / P[:, 2:3]).reshape(-1)

    def from_image(self, m: np.ndarray) -> np.ndarray:
        """``s`` from measured metric image points (N, 2) (perspective camera)."""
        m = np.asarray(m, dtype=float)
        if m.shape != (self.n_points, 2):
            raise FeatureError(f'expected ({self.n_points}, 2) image points, got {m.shape}')
        s = m.flatten()
        # s·s is finite exactly when every entry is, unless it overflows: then the exact check
        if not _isfinite(s.dot(s)) and not np.isfinite(s).all():
            raise FeatureError('image points contain NaN or inf')
        return s

    #: Thesis eq. 2.1 as a constant map: with ``b = (1, x, y, 1/Z, 1)`` per point, the
    #: products ``T = b[:3] ⊗ b[1:]`` = (x, y, 1/Z, 1, x², xy, x/Z, x, yx, y², y/Z, y)
    #: give the point's two rows of ``L`` (12 entries) as ``T @ _L_MAP`` — every entry is
    #: ±one product or ``±(1 + x²)``, ``1 + y²``, so the result is bit-for-bit that of
    #: the formula, in a few numpy calls whatever the number of points.
    _L_MAP = np.zeros((12, 12))
    for _src, _dst, _sign in ((2, 0, -1), (6, 2, 1), (5, 3, 1), (3, 4, -1), (4, 4, -1),
                              (11, 5, 1), (2, 7, -1), (10, 8, 1), (3, 9, 1), (9, 9, 1),
                              (5, 10, -1), (0, 11, -1)):
        _L_MAP[_src, _dst] = _sign
    del _src, _dst, _sign

    def interaction_matrix(self, s: np.ndarray, Z) -> np.ndarray:
        """
        Thesis eq. 2.1 stacked over the points; ``Z`` a scalar or (N,) depths.

        ``s`` is expected finite (as :meth:`from_image` and :meth:`from_geometry`
        give it): a NaN or inf in ``s`` makes that point's two rows NaN.
        """
        s = np.asarray(s, dtype=float)
        n = self.n_points
        if s.shape != (2 * n,):
            raise FeatureError(f'expected s of shape ({2 * n},), got {s.shape}')
        Z = np.asarray(Z, dtype=float)
        if n <= _PY_POINTS and '_py_points_off' not in self.__dict__:
            return self._interaction_matrix_py(s, Z)
        tpl = self.__dict__.get('_xy_template')
        if tpl is None or tpl.shape[0] != n:
            tpl = self._xy_template = np.ones((n, 5))
        b = tpl.copy()
        if Z.ndim == 0:
            z = float(Z)
            if not 0.0 < z < np.inf:
                raise FeatureError(f'depths must be finite and > 0, got '
                                   f'{np.broadcast_to(Z, (n,))}')
            b[:, 3] = 1.0 / z
        else:
            if Z.shape != (n,):
                Z = np.broadcast_to(Z, (n,))
            # exact check (NaN fails both comparisons); plain Python is cheaper for few points
            ok = (all(0.0 < z < np.inf for z in Z.tolist()) if n <= 16
                  else bool(np.all((Z > 0.0) & (Z < np.inf))))
            if not ok:
                raise FeatureError(f'depths must be finite and > 0, got {Z}')
            np.divide(1.0, Z, out=b[:, 3])
        b[:, 1:3] = s.reshape(n, 2)
        T = (b[:, :3, None] * b[:, None, 1:]).reshape(n, 12)
        return np.dot(T, self._L_MAP).reshape(2 * n, 6)

    @staticmethod
    def rows_py(xy: list, izs: list) -> list:
        """Thesis 2.1's two rows per point, flat, from ``[x0, y0, …]`` and ``[1/Z0, …]``."""
        rows = []
        for i in range(len(izs)):
            x = xy[2 * i]
            y = xy[2 * i + 1]
            iz = izs[i]
            xyv = x * y
            rows += (-iz, 0.0, x * iz, xyv, -1.0 - x * x, y,
                     0.0, -iz, y * iz, 1.0 + y * y, -xyv, -x)
        return rows

    def _interaction_matrix_py(self, s: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """
        :meth:`interaction_matrix` for a few points: the 12 entries per point in Python.

        Same products and sums as the formula (bit-for-bit), one numpy call to
        pack them: for a few points that is cheaper than any sequence of numpy
        calls (docs/PERFORMANCE.md).
        """
        n = self.n_points
        xy = s.tolist()
        if Z.ndim == 0:
            z = float(Z)
            if not 0.0 < z < _INF:
                raise FeatureError(f'depths must be finite and > 0, got '
                                   f'{np.broadcast_to(Z, (n,))}')
            izs = [1.0 / z] * n
        else:
            if Z.shape != (n,):
                Z = np.broadcast_to(Z, (n,))
            zs = Z.tolist()
            if not all(0.0 < z < _INF for z in zs):
                raise FeatureError(f'depths must be finite and > 0, got {Z}')
            izs = [1.0 / z for z in zs]
        rows = self.rows_py(xy, izs)
        if not _isfinite(sum(rows)):    # a non-finite s or product: NaN rows, as documented
            self._py_points_off = True
            try:
                return self.interaction_matrix(s, Z)
            finally:
                del self._py_points_off
        return np.array(rows).reshape(2 * n, 6)


# --------------------------------------------------------------------------
# Spherical projection helpers shared by the point, point-pair, point-cloud
# and line families (thesis §2.1.2, App. A.1).
# --------------------------------------------------------------------------

#: tolerance on ``‖p_s‖ = 1`` for measured unit vectors
UNIT_TOLERANCE = 1e-6
#: below this a chart / matrix denominator is treated as zero (singular)
SINGULAR_TOLERANCE = 1e-9


def as_unit_vectors(ps: np.ndarray, n: int | None = None) -> np.ndarray:
    """Validate ``(N, 3)`` unit vectors on the sphere and renormalise them."""
    ps = _as_points(ps, n)
    norms = row_norms(ps)
    if np.any(np.abs(norms - 1.0) > UNIT_TOLERANCE):
        raise FeatureError(f'expected unit vectors on the sphere, got norms {norms}')
    return ps / norms[:, None]


def as_distances(d, n: int) -> np.ndarray:
    """Broadcast a scalar or ``(N,)`` array of distances (or depths) and check ``> 0``."""
    d = np.asarray(d, dtype=float)
    if d.shape != (n,):
        try:
            d = np.broadcast_to(d, (n,))
        except ValueError:
            raise FeatureError(f'expected a scalar or ({n},) distances, got shape {d.shape}') \
                from None
    # finite and > 0 (NaN fails both comparisons); plain Python is cheaper for a few
    ok = (all(0.0 < x < _INF for x in d.tolist()) if n <= 16
          else bool(np.all((d > 0.0) & (d < _INF))))
    if not ok:
        raise FeatureError(f'distances must be finite and > 0, got {d}')
    return d


def spherical_projection(P: np.ndarray, n: int | None = None) -> np.ndarray:
    """``p_s = cP/‖cP‖`` for ``(N, 3)`` points in the camera frame (thesis 2.7)."""
    P = _as_points(P, n)
    r = row_norms(P)
    if np.any(r < SINGULAR_TOLERANCE):
        raise FeatureError('a point is at the projection centre (‖cP‖ = 0)')
    return P / r[:, None]


def distance_from_depth_guess(ps: np.ndarray, z_hat) -> np.ndarray:
    """
    ``‖cP‖^ = |P̂z|·√((p_sx/p_sz)² + (p_sy/p_sz)² + 1) = |P̂z|/|p_sz|`` (thesis §3.1.2).

    The thesis's constant-estimate variant: a guessed depth ``|P̂z|`` (0.8 m in
    §3.1.2, ``k|P*z|`` in §3.2) turned into a distance along the measured ray.
    """
    ps = as_unit_vectors(ps)
    z = np.abs(as_distances(np.abs(np.asarray(z_hat, dtype=float)), ps.shape[0]))
    psz = np.abs(ps[:, 2])
    if np.any(psz < SINGULAR_TOLERANCE):
        raise SingularConfiguration('depth guess undefined for a ray with p_sz = 0')
    return z / psz


def estimated_points(ps: np.ndarray, distances) -> np.ndarray:
    """
    ``cP̂ = ‖cP̂‖ p_s``: measured directions scaled by estimated distances, ``(N, 3)``.

    The point-pair, point-cloud and line families take such estimated points
    as the ``estimates`` of :meth:`Feature.interaction_matrix`.
    """
    ps = as_unit_vectors(ps)
    return ps * as_distances(distances, ps.shape[0])[:, None]


def lift_unified(m: np.ndarray, xi: float) -> np.ndarray:
    """Unified-model image points ``(N, 2)`` → unit vectors (thesis A.1 / 2.16, + root of A.4)."""
    m = np.asarray(m, dtype=float)
    if m.ndim != 2 or m.shape[1] != 2 or not np.isfinite(m).all():
        raise FeatureError(f'expected finite (N, 2) image points, got shape {m.shape}')
    if not 0.0 <= xi <= 1.0:
        raise FeatureError(f'the unified lift needs 0 <= xi <= 1, got {xi}')
    rho2 = np.sum(m * m, axis=1)
    lam = np.sqrt(1.0 + (1.0 - xi * xi) * rho2)
    k = (xi + lam) / (rho2 + 1.0)
    return np.column_stack([k * m[:, 0], k * m[:, 1], k - xi])


def project_unified(ps: np.ndarray, xi: float) -> np.ndarray:
    """Project unit vectors to unified-model metric image points ``p_s,xy/(p_sz + ξ)`` (1.3)."""
    den = ps[:, 2] + xi
    if np.any(den < SINGULAR_TOLERANCE):
        raise FeatureError('a point is outside the unified model field of view (p_sz + xi <= 0)')
    return ps[:, :2] / den[:, None]


def as_points(P: np.ndarray, n: int | None = None) -> np.ndarray:
    """Validate finite ``(N, 3)`` points (``N = n`` if given); raise :class:`FeatureError`."""
    return _as_points(P, n)


def lift_image_points(feature: Feature, m: np.ndarray, camera) -> np.ndarray:
    """
    Lift ``feature.n_points`` metric image points ``(N, 2)`` to the sphere with ``camera``.

    Checks the shape, finiteness and that the family supports the camera model.
    """
    m = np.asarray(m, dtype=float)
    n = feature.n_points
    if m.shape != (n, 2) or not np.isfinite(m).all():
        raise FeatureError(f'expected finite ({n}, 2) image points, got shape {m.shape}')
    if camera.name not in feature.cameras:
        raise FeatureError(f'{feature.name} does not support camera model {camera.name!r}')
    return camera.lift_metric(m)


class _SphericalPoints(Feature):
    """Shared machinery of the per-point families computed from ``p_s``."""

    #: components per point
    per_point: int = 2
    #: component label stems
    stems: tuple[str, ...] = ()

    def __init__(self, n_points: int):
        """Family of ``n_points`` points."""
        if int(n_points) < 1:
            raise ValueError(f'n_points must be >= 1, got {n_points}')
        self.n_points = int(n_points)

    def labels(self) -> tuple[str, ...]:
        """Component labels, point by point (built once: the nodes ask every frame)."""
        lab = self.__dict__.get('_labels')
        if lab is None or len(lab) != len(self.stems) * self.n_points:
            lab = self._labels = tuple(f'{c}{i}' for i in range(self.n_points)
                                       for c in self.stems)
        return lab

    def _check_s(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if s.shape != (self.per_point * self.n_points,):
            raise FeatureError(f'{self.name}: expected s of shape '
                               f'({self.per_point * self.n_points},), got {s.shape}')
        if not np.isfinite(s).all():
            raise FeatureError(f'{self.name}: s contains NaN or inf')
        return s.reshape(self.n_points, self.per_point)

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """``s`` from points ``cP`` ``(N, 3)`` in the camera frame."""
        return self.from_sphere(spherical_projection(P, self.n_points))

    def from_image(self, m: np.ndarray, camera) -> np.ndarray:
        """``s`` from metric image points ``(N, 2)`` lifted by ``camera`` (thesis 2.16)."""
        return self.from_sphere(lift_image_points(self, m, camera))

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """``s`` from unit vectors ``p_s`` ``(N, 3)`` (lifted image points)."""
        raise NotImplementedError

    def to_sphere(self, s: np.ndarray) -> np.ndarray:
        """Return the unit vectors ``p_s`` ``(N, 3)`` back from ``s``."""
        raise NotImplementedError

    def _rows(self, ps: np.ndarray, inv_n: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def interaction_matrix(self, s: np.ndarray, distances) -> np.ndarray:
        """``L_s`` at ``s`` given the distances ``‖cP‖`` (scalar or ``(N,)``)."""
        ps = self.to_sphere(s)
        inv_n = 1.0 / as_distances(distances, self.n_points)
        return self._rows(ps, inv_n).reshape(self.per_point * self.n_points, 6)

    def value_and_matrix(self, ps: np.ndarray, estimates) -> tuple[np.ndarray, np.ndarray]:
        """
        ``(s, L)`` from measured unit vectors ``(N, 3)`` in one pass (the nodes' every frame).

        The same as ``from_sphere(ps)`` then ``interaction_matrix(s, estimates)``, up to the
        chart's round trip ``s → p_s`` that this skips (~1e-16); ``estimates`` are what
        :meth:`interaction_matrix` takes (distances ``‖cP‖``, depths for
        :class:`PointsCylindrical`).  For up to ``_PY_POINTS`` points the values and rows
        are computed in plain Python, one numpy call packing them (a few µs instead of
        the ~40 numpy calls of the two methods); a singular or non-finite case goes the
        two methods' way, which raise the documented error.
        """
        ps = as_unit_vectors(ps, self.n_points)
        est = as_distances(estimates, self.n_points)
        if self.n_points <= _PY_POINTS:
            out = self._value_rows_py(ps.tolist(), est.tolist())
            if out is not None and _isfinite(sum(out[1])) and _isfinite(sum(out[0])):
                return np.array(out[0]), np.array(out[1]).reshape(-1, 6)
        s = self.from_sphere(ps)
        return s, self.interaction_matrix(s, est)

    def _value_rows_py(self, ps: list, est: list) -> tuple[list, list] | None:
        """``s`` and the rows of ``L`` as flat lists, or None to let the numpy path decide."""
        return None


class PointsSphere(_SphericalPoints):
    """
    ``s = (p_s0, …, p_sN−1)``, the unit vectors themselves (thesis 2.7, 2.11).

    Redundant (3 values per point, ``‖p_s‖ = 1``) but singularity-free; the
    2-parameter charts are :class:`PointsSphericalCartesian` and
    :class:`PointsSpherical`.
    """

    name = 'point_sphere'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})
    per_point = 3
    stems = ('psx', 'psy', 'psz')

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """``s`` is ``p_s`` flattened."""
        return as_unit_vectors(ps, self.n_points).reshape(-1).copy()

    def to_sphere(self, s: np.ndarray) -> np.ndarray:
        """``p_s`` from ``s`` (checks the unit norm)."""
        return as_unit_vectors(self._check_s(s), self.n_points)

    def _rows(self, ps: np.ndarray, inv_n: np.ndarray) -> np.ndarray:
        # thesis 2.11: L = [(p_s p_sᵀ − I3)/‖cP‖, [p_s]×]
        L = np.empty((self.n_points, 3, 6))
        L[:, :, :3] = (ps[:, :, None] * ps[:, None, :] - np.eye(3)) * inv_n[:, None, None]
        L[:, :, 3:] = skew(ps)
        return L

    def _value_rows_py(self, ps, est):
        # thesis 2.11, as _rows computes it entry by entry
        s, rows = [], []
        for (x, y, z), d in zip(ps, est):
            iv = 1.0 / d
            s += (x, y, z)
            rows += ((x * x - 1.0) * iv, x * y * iv, x * z * iv, 0.0, -z, y,
                     y * x * iv, (y * y - 1.0) * iv, y * z * iv, z, 0.0, -x,
                     z * x * iv, z * y * iv, (z * z - 1.0) * iv, -y, x, 0.0)
        return s, rows


class PointsSphericalCartesian(_SphericalPoints):
    """
    ``s_n1 = (φx, φy)`` per point, ``φx = atan2(p_sx, p_sz)``, ``φy = atan2(p_sy, p_sz)``.

    Spherical-Cartesian coordinates (thesis 2.12), with ``atan2`` so the chart
    covers the whole sphere except ``p_sx = p_sz = 0`` and ``p_sy = p_sz = 0``.
    The chart cannot be inverted on ``p_sz = 0`` (both angles are ±π/2 there),
    which :meth:`to_sphere` reports as :class:`SingularConfiguration`.
    """

    name = 'point_spherical_cartesian'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})
    stems = ('phix', 'phiy')

    def angular(self) -> np.ndarray:
        """Both components are angles."""
        return np.ones(self.size, dtype=bool)

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """Thesis 2.12 (atan2 form)."""
        ps = as_unit_vectors(ps, self.n_points)
        if np.any(np.hypot(ps[:, 0], ps[:, 2]) < SINGULAR_TOLERANCE) or \
                np.any(np.hypot(ps[:, 1], ps[:, 2]) < SINGULAR_TOLERANCE):
            raise SingularConfiguration('spherical-Cartesian chart undefined at '
                                        'p_sx = p_sz = 0 or p_sy = p_sz = 0')
        return np.column_stack([np.arctan2(ps[:, 0], ps[:, 2]),
                                np.arctan2(ps[:, 1], ps[:, 2])]).reshape(-1)

    def to_sphere(self, s: np.ndarray) -> np.ndarray:
        """Inverse chart: ``p_s ∝ (sφx|cφy|, |cφx|sφy, cφx|cφy|)``."""
        return chart_inverse_cartesian(self._check_s(s))

    def _rows(self, ps: np.ndarray, inv_n: np.ndarray) -> np.ndarray:
        # thesis 2.13, written with c²φx = p_sz²/(p_sx²+p_sz²), tφx = p_sx/p_sz
        # (same for y) so that no 1/p_sz remains:
        #   L_φx = [−p_sz, 0, p_sx]/(N a) | [p_sx p_sy/a, −1, p_sy p_sz/a],  a = p_sx² + p_sz²
        #   L_φy = [0, −p_sz, p_sy]/(N b) | [1, −p_sx p_sy/b, −p_sx p_sz/b], b = p_sy² + p_sz²
        x, y, z = ps[:, 0], ps[:, 1], ps[:, 2]
        a = x * x + z * z
        b = y * y + z * z
        L = np.zeros((self.n_points, 2, 6))
        L[:, 0, 0] = -z * inv_n / a
        L[:, 0, 2] = x * inv_n / a
        L[:, 0, 3] = x * y / a
        L[:, 0, 4] = -1.0
        L[:, 0, 5] = y * z / a
        L[:, 1, 1] = -z * inv_n / b
        L[:, 1, 2] = y * inv_n / b
        L[:, 1, 3] = 1.0
        L[:, 1, 4] = -x * y / b
        L[:, 1, 5] = -x * z / b
        return L

    def _value_rows_py(self, ps, est):
        # thesis 2.12 (atan2 form) and 2.13 as _rows writes it
        s, rows = [], []
        hypot, atan2 = math.hypot, math.atan2
        for (x, y, z), d in zip(ps, est):
            if hypot(x, z) < SINGULAR_TOLERANCE or hypot(y, z) < SINGULAR_TOLERANCE:
                return None
            iv = 1.0 / d
            a = x * x + z * z
            b = y * y + z * z
            s += (atan2(x, z), atan2(y, z))
            rows += (-z * iv / a, 0.0, x * iv / a, x * y / a, -1.0, y * z / a,
                     0.0, -z * iv / b, y * iv / b, 1.0, -x * y / b, -x * z / b)
        return s, rows


def chart_inverse_cartesian(phi: np.ndarray) -> np.ndarray:
    """
    Return unit vectors ``(N, 3)`` from ``(N, 2)`` spherical-Cartesian angles (2.12/2.35⁻¹).

    ``v ∝ (sin φx |cos φy|, |cos φx| sin φy, cos φx |cos φy|)``; both cosines
    must share the sign of ``v_z``, and ``v_z = 0`` is not invertible.
    """
    cx, sx = np.cos(phi[:, 0]), np.sin(phi[:, 0])
    cy, sy = np.cos(phi[:, 1]), np.sin(phi[:, 1])
    if np.any(np.abs(cx * cy) < SINGULAR_TOLERANCE):
        raise SingularConfiguration('spherical-Cartesian chart not invertible at z = 0')
    if np.any(cx * cy < 0):
        raise FeatureError('inconsistent spherical-Cartesian angles (cos φx, cos φy differ '
                           'in sign)')
    v = np.column_stack([sx * np.abs(cy), np.abs(cx) * sy, cx * np.abs(cy)])
    return v / row_norms(v)[:, None]


class PointsSpherical(_SphericalPoints):
    """
    ``s_n2 = (φ, θ)`` per point, ``φ = arccos p_sz``, ``θ = atan2(p_sy, p_sx)`` (thesis 2.14).

    Singular only at the poles ``p_sx = p_sy = 0`` (never reached on sensors
    with a central dead zone); ``φ`` is computed as ``atan2(√(p_sx²+p_sy²), p_sz)``.
    """

    name = 'point_spherical'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})
    stems = ('phi', 'theta')

    def angular(self) -> np.ndarray:
        """Both components are angles (θ needs the wrapping)."""
        return np.ones(self.size, dtype=bool)

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """Thesis 2.14 (atan2 forms)."""
        ps = as_unit_vectors(ps, self.n_points)
        rho = np.hypot(ps[:, 0], ps[:, 1])
        if np.any(rho < SINGULAR_TOLERANCE):
            raise SingularConfiguration('spherical chart undefined at the poles (p_sx = p_sy = 0)')
        return np.column_stack([np.arctan2(rho, ps[:, 2]),
                                np.arctan2(ps[:, 1], ps[:, 0])]).reshape(-1)

    def to_sphere(self, s: np.ndarray) -> np.ndarray:
        """``p_s = (sφ cθ, sφ sθ, cφ)``."""
        s = self._check_s(s)
        sp = np.sin(s[:, 0])
        return np.column_stack([sp * np.cos(s[:, 1]), sp * np.sin(s[:, 1]), np.cos(s[:, 0])])

    def _rows(self, ps: np.ndarray, inv_n: np.ndarray) -> np.ndarray:
        # thesis 2.15
        rho = np.hypot(ps[:, 0], ps[:, 1])
        if np.any(rho < SINGULAR_TOLERANCE):
            raise SingularConfiguration('L of (φ, θ) is singular at the poles (sin φ = 0)')
        ct, st = ps[:, 0] / rho, ps[:, 1] / rho
        cp, sp = ps[:, 2], rho
        L = np.zeros((self.n_points, 2, 6))
        L[:, 0, 0] = -ct * cp * inv_n
        L[:, 0, 1] = -st * cp * inv_n
        L[:, 0, 2] = sp * inv_n
        L[:, 0, 3] = st
        L[:, 0, 4] = -ct
        L[:, 1, 0] = st * inv_n / sp
        L[:, 1, 1] = -ct * inv_n / sp
        L[:, 1, 3] = ct * cp / sp
        L[:, 1, 4] = st * cp / sp
        L[:, 1, 5] = -1.0
        return L

    def _value_rows_py(self, ps, est):
        # thesis 2.14 (atan2 forms) and 2.15 as _rows writes them
        s, rows = [], []
        hypot, atan2 = math.hypot, math.atan2
        for (x, y, z), d in zip(ps, est):
            rho = hypot(x, y)
            if rho < SINGULAR_TOLERANCE:
                return None
            iv = 1.0 / d
            ct, st = x / rho, y / rho
            s += (atan2(rho, z), atan2(y, x))
            rows += (-ct * z * iv, -st * z * iv, rho * iv, st, -ct, 0.0,
                     st * iv / rho, -ct * iv / rho, 0.0, ct * z / rho, st * z / rho, -1.0)
        return s, rows


def points_spherical_to_cartesian(s: np.ndarray) -> np.ndarray:
    """
    Chart change ``(φ, θ) → (φx, φy)`` per point (digest §3.1, by analogy with 2.37).

    Satisfies ``tan θ = tan φy/tan φx`` and ``tan²φ = tan²φx + tan²φy``.
    """
    s = np.asarray(s, dtype=float)
    n = s.size // 2
    ps = PointsSpherical(n).to_sphere(s)
    return PointsSphericalCartesian(n).from_sphere(ps)


def points_cartesian_to_spherical(s: np.ndarray) -> np.ndarray:
    """Chart change ``(φx, φy) → (φ, θ)`` per point (inverse of the above)."""
    s = np.asarray(s, dtype=float)
    n = s.size // 2
    ps = PointsSphericalCartesian(n).to_sphere(s)
    return PointsSpherical(n).from_sphere(ps)


class PointsCatadioptric(_SphericalPoints):
    """
    ``s1 = (x, y)`` per point in the unified-model metric image, parameter ξ (thesis 2.2).

    ``x = p_sx/(p_sz + ξ)``, ``y = p_sy/(p_sz + ξ)`` (thesis 1.3); ``ξ = 0`` is
    the perspective :class:`PointsXY` except that the estimates are distances
    ``‖cP‖`` instead of depths.
    """

    name = 'point_catadioptric'
    cameras = frozenset({'perspective', 'unified'})
    stems = ('x', 'y')

    def __init__(self, n_points: int, xi: float):
        """Family of ``n_points`` points for a unified camera of parameter ``xi`` ∈ [0, 1]."""
        super().__init__(n_points)
        xi = float(xi)
        if not 0.0 <= xi <= 1.0 or not np.isfinite(xi):
            raise ValueError(f'xi must be in [0, 1], got {xi}')
        self.xi = xi

    @classmethod
    def for_camera(cls, n_points: int, camera) -> 'PointsCatadioptric':
        """Family matching a camera's ξ (``PerspectiveCamera`` has ξ = 0)."""
        if camera.name not in cls.cameras:
            raise FeatureError(f'{cls.name} does not support camera model {camera.name!r}')
        return cls(n_points, getattr(camera, 'xi', 0.0))

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """Project the unit vectors with the unified model (thesis 1.3)."""
        return project_unified(as_unit_vectors(ps, self.n_points), self.xi).reshape(-1)

    def from_image(self, m: np.ndarray, camera=None) -> np.ndarray:
        """``s`` is the measured metric image points ``(N, 2)`` (camera ξ must match)."""
        if camera is not None:
            if camera.name not in self.cameras:
                raise FeatureError(f'{self.name} does not support camera model {camera.name!r}')
            if abs(getattr(camera, 'xi', 0.0) - self.xi) > 1e-12:
                raise FeatureError(f'camera xi {camera.xi} differs from the family xi {self.xi}')
        m = np.asarray(m, dtype=float)
        if m.shape != (self.n_points, 2) or not np.isfinite(m).all():
            raise FeatureError(f'expected finite ({self.n_points}, 2) image points, '
                               f'got shape {m.shape}')
        return m.reshape(-1).copy()

    def to_sphere(self, s: np.ndarray) -> np.ndarray:
        """Lift with thesis A.1."""
        return lift_unified(self._check_s(s), self.xi)

    def interaction_matrix(self, s: np.ndarray, distances) -> np.ndarray:
        """Thesis 2.2 stacked over the points, ``distances`` = ``‖cP‖`` (scalar or ``(N,)``)."""
        m = self._check_s(s)
        inv_n = 1.0 / as_distances(distances, self.n_points)
        xi = self.xi
        x, y = m[:, 0], m[:, 1]
        lam = np.sqrt(1.0 + (1.0 - xi * xi) * (x * x + y * y))
        alpha = 1.0 - xi * (xi + lam)
        den = xi + lam
        L = np.empty((self.n_points, 2, 6))
        L[:, 0, 0] = -(1.0 + y * y + x * x * alpha) * inv_n / den
        L[:, 0, 1] = xi * x * y * inv_n
        L[:, 0, 2] = x * lam * inv_n
        L[:, 0, 3] = x * y
        L[:, 0, 4] = -((1.0 + x * x) * lam - xi * y * y) / den
        L[:, 0, 5] = y
        L[:, 1, 0] = xi * x * y * inv_n
        L[:, 1, 1] = -(1.0 + x * x + y * y * alpha) * inv_n / den
        L[:, 1, 2] = y * lam * inv_n
        L[:, 1, 3] = ((1.0 + y * y) * lam - xi * x * x) / den
        L[:, 1, 4] = -x * y
        L[:, 1, 5] = -x
        return L.reshape(2 * self.n_points, 6)

    def _value_rows_py(self, ps, est):
        # thesis 1.3 for s, then 2.2 as interaction_matrix writes it
        s, rows = [], []
        xi = self.xi
        sqrt = math.sqrt
        for (px, py, pz), d in zip(ps, est):
            den = pz + xi
            if den < SINGULAR_TOLERANCE:
                return None
            x, y = px / den, py / den
            iv = 1.0 / d
            lam = sqrt(1.0 + (1.0 - xi * xi) * (x * x + y * y))
            alpha = 1.0 - xi * (xi + lam)
            dl = xi + lam
            s += (x, y)
            rows += (-(1.0 + y * y + x * x * alpha) * iv / dl, xi * x * y * iv, x * lam * iv,
                     x * y, -((1.0 + x * x) * lam - xi * y * y) / dl, y,
                     xi * x * y * iv, -(1.0 + x * x + y * y * alpha) * iv / dl, y * lam * iv,
                     ((1.0 + y * y) * lam - xi * x * x) / dl, -x * y, -x)
        return s, rows


class PointsCylindrical(_SphericalPoints):
    """
    ``s2 = (ρ, θ)`` per point: cylindrical coordinates of the perspective image (thesis 2.3).

    ``ρ = √(x² + y²)``, ``θ = atan2(y, x)`` with ``x = X/Z``, ``y = Y/Z``
    [Iwatsuki 05]; the estimates are depths ``Z``.  Singular at ``ρ = 0``.
    """

    name = 'point_cylindrical'
    cameras = frozenset({'perspective'})
    stems = ('rho', 'theta')

    def angular(self) -> np.ndarray:
        """θ is an angle."""
        return np.tile([False, True], self.n_points)

    def from_xy(self, m: np.ndarray) -> np.ndarray:
        """``(ρ, θ)`` from normalised perspective image points ``(N, 2)``."""
        m = np.asarray(m, dtype=float)
        if m.shape != (self.n_points, 2) or not np.isfinite(m).all():
            raise FeatureError(f'expected finite ({self.n_points}, 2) image points, '
                               f'got shape {m.shape}')
        rho = np.hypot(m[:, 0], m[:, 1])
        if np.any(rho < SINGULAR_TOLERANCE):
            raise SingularConfiguration('cylindrical coordinates undefined at rho = 0')
        return np.column_stack([rho, np.arctan2(m[:, 1], m[:, 0])]).reshape(-1)

    def from_geometry(self, P: np.ndarray) -> np.ndarray:
        """``s`` from points ``cP`` ``(N, 3)``; needs ``Z > 0``."""
        P = _as_points(P, self.n_points)
        if np.any(P[:, 2] <= 0):
            raise FeatureError('a point is behind the camera (Z <= 0)')
        return self.from_xy(P[:, :2] / P[:, 2:3])

    def from_sphere(self, ps: np.ndarray) -> np.ndarray:
        """``s`` from unit vectors (needs ``p_sz > 0``)."""
        ps = as_unit_vectors(ps, self.n_points)
        if np.any(ps[:, 2] < SINGULAR_TOLERANCE):
            raise FeatureError('a ray has p_sz <= 0: no perspective image')
        return self.from_xy(ps[:, :2] / ps[:, 2:3])

    def from_image(self, m: np.ndarray, camera=None) -> np.ndarray:
        """``s`` from metric perspective image points ``(N, 2)``."""
        if camera is not None and camera.name not in self.cameras:
            raise FeatureError(f'{self.name} does not support camera model {camera.name!r}')
        return self.from_xy(m)

    def interaction_matrix(self, s: np.ndarray, Z) -> np.ndarray:
        """Thesis 2.3 stacked over the points; ``Z`` a scalar or ``(N,)`` depths."""
        s = self._check_s(s)
        iz = 1.0 / as_distances(Z, self.n_points)
        rho, th = s[:, 0], s[:, 1]
        if np.any(np.abs(rho) < SINGULAR_TOLERANCE):
            raise SingularConfiguration('L of (rho, theta) is singular at rho = 0')
        c, si = np.cos(th), np.sin(th)
        L = np.zeros((self.n_points, 2, 6))
        L[:, 0, 0] = -c * iz
        L[:, 0, 1] = -si * iz
        L[:, 0, 2] = rho * iz
        L[:, 0, 3] = (1.0 + rho * rho) * si
        L[:, 0, 4] = -(1.0 + rho * rho) * c
        L[:, 1, 0] = si * iz / rho
        L[:, 1, 1] = -c * iz / rho
        L[:, 1, 3] = c / rho
        L[:, 1, 4] = si / rho
        L[:, 1, 5] = -1.0
        return L.reshape(2 * self.n_points, 6)

    def _value_rows_py(self, ps, est):
        # (ρ, θ) of the perspective image of p_s, then thesis 2.3 (estimates: depths Z)
        s, rows = [], []
        hypot, atan2, cos, sin = math.hypot, math.atan2, math.cos, math.sin
        for (px, py, pz), z in zip(ps, est):
            if pz < SINGULAR_TOLERANCE:
                return None
            x, y = px / pz, py / pz
            rho = hypot(x, y)
            if rho < SINGULAR_TOLERANCE:
                return None
            th = atan2(y, x)
            c, si = cos(th), sin(th)
            iz = 1.0 / z
            k = 1.0 + rho * rho
            s += (rho, th)
            rows += (-c * iz, -si * iz, rho * iz, k * si, -k * c, 0.0,
                     si * iz / rho, -c * iz / rho, 0.0, c / rho, si / rho, -1.0)
        return s, rows
