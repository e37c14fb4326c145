"""
Ray-castable shapes in the camera frame: balls, capsules, planar annuli and polygons.

Rays leave the camera centre (the origin) along unit vectors ``u``.  Each
primitive group holds ``n`` elements and offers, all vectorised:

* ``hit(u, elem)`` — ray parameter ``t`` (= distance, ``u`` unit) of the first
  intersection of ray ``u[k]`` with element ``elem[k]``; ``inf`` on a miss;
* ``classify(u, delta, elem)`` — for a pixel whose rays all lie within angle
  ``delta`` of its centre ray ``u``: ``(candidate, interior)`` masks, where
  *candidate* means some ray of the pixel may hit the element and *interior*
  means every ray of the pixel hits it (both conservative);
* ``bound_points()`` — ``(n, K, 3)`` points whose images bound each
  element's image (used for its pixel bounding box), and ``(n,)`` flags of
  elements whose image may be unbounded or wrap (then the whole image is used).

These are exact geometric tests, not image-space approximations, so any
central camera model renders the true silhouettes.
"""

from __future__ import annotations

import numpy as np

from ..geometry.vectors import cross

__all__ = ['Balls', 'Capsules', 'Annuli', 'Polygons']

#: rim sample count for bounding boxes, and the factor that turns the inscribed
#: polygon of the samples into a circumscribed one
_RIM = 48
_CIRCUM = 1.0 / np.cos(np.pi / _RIM)


def _frame(a: np.ndarray):
    """Two unit vectors completing each unit vector of ``a`` (n, 3) to an orthonormal frame."""
    ref = np.where((np.abs(a[:, 0]) < 0.9)[:, None], [[1.0, 0, 0]], [[0, 1.0, 0]])
    e1 = cross(a, ref)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, cross(a, e1)


def _cone_rims(axis: np.ndarray, half: np.ndarray, n: int = _RIM) -> np.ndarray:
    """(m, n, 3) unit vectors on cones of half-angle ``half`` around unit ``axis`` (m, 3)."""
    e1, e2 = _frame(axis)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    c, s = np.cos(half)[:, None, None], np.sin(half)[:, None, None]
    ring = np.cos(t)[None, :, None] * e1[:, None] + np.sin(t)[None, :, None] * e2[:, None]
    return c * axis[:, None] + s * ring


def _rows(n: int, elem: np.ndarray):
    """
    Index of the per-element arrays for the rays' elements ``elem``.

    One element (a line, a polygon, a tag: the common case): the slice
    ``0:1``, which broadcasts against the rays instead of gathering one
    copy of the element per ray.
    """
    return slice(0, 1) if n == 1 else elem


def _ball_t(u: np.ndarray, c: np.ndarray, r: np.ndarray) -> np.ndarray:
    """First positive intersection of rays ``u`` with balls (c, r); inf if none."""
    b = np.einsum('ij,ij->i', u, c)
    disc = b * b - (np.einsum('ij,ij->i', c, c) - r * r)
    sq = np.sqrt(np.maximum(disc, 0.0))
    t = b - sq
    t = np.where(t > 0, t, b + sq)
    return np.where((disc >= 0) & (t > 0), t, np.inf)


class Balls:
    """Solid balls: centres ``c`` (n, 3), radii ``r`` (n,), grey levels (n,)."""

    def __init__(self, centers, radii, intensities):
        """Centres and radii in metres, camera frame."""
        self.c = np.atleast_2d(np.asarray(centers, dtype=float))
        self.r = np.asarray(radii, dtype=float).reshape(-1)
        self.intensity = np.asarray(intensities, dtype=float).reshape(-1)
        if not (len(self.c) == len(self.r) == len(self.intensity)):
            raise ValueError('centres, radii and intensities must have the same length')
        if not (np.all(np.isfinite(self.c)) and np.all(self.r > 0)):
            raise ValueError('ball centres must be finite and radii positive')
        self.d = np.linalg.norm(self.c, axis=1)
        inside = self.d <= self.r
        dd = np.where(inside, 1.0, self.d)
        self.axis = np.where(inside[:, None], [[0, 0, 1.0]], self.c / dd[:, None])
        self.sin_a = np.where(inside, 1.0, self.r / dd)
        self.cos_a = np.sqrt(1.0 - self.sin_a ** 2)
        self.cos_a = np.where(inside, -1.0, self.cos_a)

    def __len__(self) -> int:
        """Return the number of balls."""
        return len(self.r)

    def hit(self, u, elem):
        """Distance to the first intersection (inf on a miss)."""
        return _ball_t(u, self.c[elem], self.r[elem])

    def classify(self, u, delta, elem):
        """Cone test: the ray hits iff its angle to the axis is ≤ asin(r/‖c‖)."""
        cu = np.einsum('ij,ij->i', u, self.axis[elem])
        ca, sa = self.cos_a[elem], self.sin_a[elem]
        cd, sd = np.cos(delta), np.sin(delta)
        alpha = np.arctan2(sa, ca)
        cand = (alpha + delta >= np.pi) | (cu >= ca * cd - sa * sd)
        interior = (alpha > delta) & (cu > ca * cd + sa * sd)
        return cand, interior

    def bound_points(self):
        """Rims of the silhouette cones, slightly widened; unbounded if half-angle ≥ 80°."""
        alpha = np.arctan2(self.sin_a, self.cos_a)
        wide = np.arctan(np.tan(np.minimum(alpha, 1.4)) * _CIRCUM) * 1.001 + 1e-6
        return _cone_rims(self.axis, wide), alpha > np.deg2rad(80.0)


class Capsules:
    """Tubes with round ends: segments ``a``→``b`` (n, 3) and radii ``r`` (n,)."""

    def __init__(self, a, b, radii, intensities):
        """Segment ends and tube radii in metres, camera frame."""
        self.a = np.atleast_2d(np.asarray(a, dtype=float))
        self.b = np.atleast_2d(np.asarray(b, dtype=float))
        self.r = np.asarray(radii, dtype=float).reshape(-1)
        self.intensity = np.asarray(intensities, dtype=float).reshape(-1)
        if not (len(self.a) == len(self.b) == len(self.r) == len(self.intensity)):
            raise ValueError('segment ends, radii and intensities must have the same length')
        if not (np.all(np.isfinite(self.a)) and np.all(np.isfinite(self.b))
                and np.all(self.r > 0)):
            raise ValueError('capsule ends must be finite and radii positive')

    def __len__(self) -> int:
        """Return the number of capsules."""
        return len(self.r)

    def _ray_segment(self, u, elem):
        """Distance between each ray and its segment, and the distance from the camera."""
        k = _rows(len(self.r), elem)
        A, B = self.a[k], self.b[k]
        v = B - A
        vv = np.maximum(np.einsum('ij,ij->i', v, v), 1e-300)

        def point_ray(Q):
            tq = np.maximum(np.einsum('ij,ij->i', Q, u), 0.0)
            return np.linalg.norm(Q - tq[:, None] * u, axis=1), np.linalg.norm(Q, axis=1)

        dA, rA = point_ray(A)
        dB, rB = point_ray(B)
        best, rng = np.where(dA < dB, dA, dB), np.where(dA < dB, rA, rB)
        # origin (t = 0) to the segment
        s0 = np.clip(-np.einsum('ij,ij->i', A, v) / vv, 0.0, 1.0)
        Q0 = A + s0[:, None] * v
        d0 = np.linalg.norm(Q0, axis=1)
        sel = d0 < best
        best, rng = np.where(sel, d0, best), np.where(sel, d0, rng)
        # interior stationary point of the line-line distance
        # (t, s) minimising |t u − A − s v|²: the normal equations
        b = np.einsum('ij,ij->i', u, v)
        uA = np.einsum('ij,ij->i', u, A)
        vA = np.einsum('ij,ij->i', v, A)
        den = vv - b * b
        ok = den > 1e-12 * vv
        den = np.where(ok, den, 1.0)
        t = (vv * uA - b * vA) / den
        s = (b * uA - vA) / den
        ok &= (t >= 0) & (s >= 0) & (s <= 1)
        P = t[:, None] * u - (A + s[:, None] * v)
        dl = np.linalg.norm(P, axis=1)
        sel = ok & (dl < best)
        best, rng = np.where(sel, dl, best), np.where(sel, np.abs(t), rng)
        return best, rng

    def hit(self, u, elem):
        """First intersection with the cylinder body or an end ball (inf on a miss)."""
        k = _rows(len(self.r), elem)
        A, B, r = self.a[k], self.b[k], self.r[k]
        ba = B - A
        oa = -A
        baba = np.einsum('ij,ij->i', ba, ba)
        bard = np.einsum('ij,ij->i', ba, u)
        baoa = np.einsum('ij,ij->i', ba, oa)
        rdoa = np.einsum('ij,ij->i', u, oa)
        oaoa = np.einsum('ij,ij->i', oa, oa)
        qa = baba - bard * bard
        qb = baba * rdoa - baoa * bard
        qc = baba * oaoa - baoa * baoa - r * r * baba
        h = qb * qb - qa * qc
        ok = (h >= 0) & (qa > 1e-300)
        t = (-qb - np.sqrt(np.maximum(h, 0.0))) / np.where(qa > 1e-300, qa, 1.0)
        y = baoa + t * bard
        body = np.where(ok & (t > 0) & (y > 0) & (y < baba), t, np.inf)
        return np.minimum(body, np.minimum(_ball_t(u, A, r), _ball_t(u, B, r)))

    def classify(self, u, delta, elem):
        """Ray-to-segment distance against the radius, with a margin of 2·δ·range."""
        dist, rng = self._ray_segment(u, elem)
        r = self.r[elem]
        m = 2.0 * np.sin(delta) * (rng + r) + 1e-12
        return dist <= r + m, dist < r - m

    def bound_points(self, samples: int = 17):
        """Rims of balls along the axis that together cover each capsule."""
        s = np.linspace(0.0, 1.0, samples)
        C = self.a[:, None] + s[None, :, None] * (self.b - self.a)[:, None]
        step = np.linalg.norm(self.b - self.a, axis=1) / (samples - 1)
        rr = np.repeat(self.r + 0.5 * step + 1e-9, samples)
        balls = Balls(C.reshape(-1, 3), rr, np.zeros(len(rr)))
        pts, unb = balls.bound_points()
        n = len(self.r)
        return pts.reshape(n, -1, 3), unb.reshape(n, samples).any(axis=1)


class Annuli:
    """Planar rings ``r_in ≤ ‖X − c‖ ≤ r_out`` in the plane through ``c`` with normal ``n``."""

    def __init__(self, centers, normals, r_in, r_out, intensities):
        """Centres, unit normals, inner (0: filled disc) and outer radii, camera frame."""
        self.c = np.atleast_2d(np.asarray(centers, dtype=float))
        n = np.atleast_2d(np.asarray(normals, dtype=float))
        self.n = n / np.linalg.norm(n, axis=1, keepdims=True)
        self.r_in = np.asarray(r_in, dtype=float).reshape(-1)
        self.r_out = np.asarray(r_out, dtype=float).reshape(-1)
        self.intensity = np.asarray(intensities, dtype=float).reshape(-1)
        if not (len(self.c) == len(self.n) == len(self.r_in) == len(self.r_out)
                == len(self.intensity)):
            raise ValueError('annulus parameters must have the same length')
        if np.any(self.r_in < 0) or np.any(self.r_out <= self.r_in):
            raise ValueError('annulus radii must satisfy 0 <= r_in < r_out')
        self.h = np.einsum('ij,ij->i', self.n, self.c)      # plane n·X = h

    def __len__(self) -> int:
        """Return the number of annuli."""
        return len(self.r_in)

    def _plane(self, u, elem):
        nu = np.einsum('ij,ij->i', u, self.n[elem])
        safe = np.where(np.abs(nu) > 1e-300, nu, 1e-300)
        t = self.h[elem] / safe
        X = t[:, None] * u - self.c[elem]
        return nu, t, np.linalg.norm(X, axis=1)

    def hit(self, u, elem):
        """Ray–plane intersection inside the ring (inf on a miss)."""
        _, t, rho = self._plane(u, elem)
        ok = (t > 0) & np.isfinite(t) & (rho >= self.r_in[elem]) & (rho <= self.r_out[elem])
        return np.where(ok, t, np.inf)

    def classify(self, u, delta, elem):
        """In-plane radial test; pixels that straddle the plane's horizon are boundary."""
        nu, t, rho = self._plane(u, elem)
        sd = np.sin(delta)
        edge = np.abs(nu) < 2.0 * sd
        anu = np.where(edge, 1.0, np.abs(nu))
        m = 2.0 * sd * np.abs(t) * (1.0 + 2.0 / anu) + 1e-12
        front = t > 0
        ri, ro = self.r_in[elem], self.r_out[elem]
        cand = edge | (front & (rho <= ro + m) & ((ri <= 0) | (rho >= ri - m)))
        interior = ~edge & front & (rho < ro - m) & ((ri <= 0) | (rho > ri + m))
        return cand, interior

    def bound_points(self):
        """Return the outer rim (circumscribed polygon) plus the centre."""
        e1, e2 = _frame(self.n)
        t = np.linspace(0, 2 * np.pi, _RIM, endpoint=False)
        ring = np.cos(t)[None, :, None] * e1[:, None] + np.sin(t)[None, :, None] * e2[:, None]
        rim = self.c[:, None] + (self.r_out * _CIRCUM * 1.001)[:, None, None] * ring
        return np.concatenate([rim, self.c[:, None]], axis=1), np.zeros(len(self.c), bool)


def _segment_distance(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from 2D points ``q`` (m, 2) to segments ``a``→``b`` (m, 2)."""
    ab = b - a
    ab2 = np.maximum(np.einsum('ij,ij->i', ab, ab), 1e-300)
    t = np.clip(np.einsum('ij,ij->i', q - a, ab) / ab2, 0.0, 1.0)
    return np.linalg.norm(q - a - t[:, None] * ab, axis=1)


class Polygons:
    """
    Filled planar polygons, ``n`` of them with ``K`` vertices each (camera frame).

    Vertices ``(n, K, 3)`` in order along the boundary; each polygon must be
    planar and simple (convex or not: the inside test counts crossings).
    """

    def __init__(self, vertices, intensities):
        """Vertices in metres (n, K, 3), camera frame; grey levels (n,)."""
        V = np.asarray(vertices, dtype=float)
        if V.ndim == 2:
            V = V[None]
        self.intensity = np.asarray(intensities, dtype=float).reshape(-1)
        if V.ndim != 3 or V.shape[1] < 3 or V.shape[2] != 3 or not np.all(np.isfinite(V)):
            raise ValueError(f'polygon vertices must be finite (n, K >= 3, 3), got {V.shape}')
        if len(V) != len(self.intensity):
            raise ValueError('vertices and intensities must have the same length')
        self.v = V
        self.o = V.mean(axis=1)
        d = V - self.o[:, None]
        nrm = cross(d, np.roll(d, -1, axis=1)).sum(axis=1)     # Newell
        size = np.linalg.norm(nrm, axis=1)
        if np.any(size <= 1e-12 * np.max(np.abs(d), axis=(1, 2)) ** 2):
            raise ValueError('a polygon has zero area')
        self.n = nrm / size[:, None]
        if np.any(np.abs(np.einsum('nkj,nj->nk', d, self.n)) > 1e-9 * np.abs(d).max()):
            raise ValueError('a polygon is not planar')
        ref = np.where((np.abs(self.n[:, 0]) < 0.9)[:, None], [[1.0, 0, 0]], [[0, 1.0, 0]])
        self.e1 = cross(self.n, ref)
        self.e1 /= np.linalg.norm(self.e1, axis=1, keepdims=True)
        self.e2 = cross(self.n, self.e1)
        #: in-plane 2D vertices (n, K, 2)
        self.uv = np.stack([np.einsum('nkj,nj->nk', d, self.e1),
                            np.einsum('nkj,nj->nk', d, self.e2)], axis=-1)
        self.h = np.einsum('ij,ij->i', self.n, self.o)      # plane n·X = h

    def __len__(self) -> int:
        """Return the number of polygons."""
        return len(self.v)

    def _plane(self, u, elem, boundary: bool = True):
        """
        Return ``n·u``, the plane's ray parameter, inside, and the boundary distance.

        ``boundary=False`` skips the distance to the edges (returned as None):
        :meth:`hit` only needs the crossing-number test.
        """
        sel = _rows(len(self.v), elem)
        nu = np.einsum('ij,ij->i', u, self.n[sel])
        t = self.h[sel] / np.where(np.abs(nu) > 1e-300, nu, 1e-300)
        X = t[:, None] * u - self.o[sel]
        q = np.stack([np.einsum('ij,ij->i', X, self.e1[sel]),
                      np.einsum('ij,ij->i', X, self.e2[sel])], axis=-1)
        P = self.uv[sel]
        inside = np.zeros(len(u), bool)
        dist = np.full(len(u), np.inf) if boundary else None
        for k in range(P.shape[1]):
            a, b = P[:, k], P[:, (k + 1) % P.shape[1]]
            crosses = (a[:, 1] > q[:, 1]) != (b[:, 1] > q[:, 1])
            with np.errstate(divide='ignore', invalid='ignore'):
                xc = a[:, 0] + (q[:, 1] - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
            inside ^= crosses & (q[:, 0] < xc)
            if boundary:
                dist = np.minimum(dist, _segment_distance(q, a, b))
        return nu, t, inside, dist

    def hit(self, u, elem):
        """Ray–plane intersection inside the polygon (inf on a miss)."""
        _, t, inside, _ = self._plane(u, elem, boundary=False)
        return np.where((t > 0) & np.isfinite(t) & inside, t, np.inf)

    def classify(self, u, delta, elem):
        """In-plane distance to the boundary against the pixel's footprint (as the annuli)."""
        nu, t, inside, dist = self._plane(u, elem)
        sd = np.sin(delta)
        edge = np.abs(nu) < 2.0 * sd
        anu = np.where(edge, 1.0, np.abs(nu))
        m = 2.0 * sd * np.abs(t) * (1.0 + 2.0 / anu) + 1e-12
        front = t > 0
        cand = edge | (front & (inside | (dist <= m)))
        interior = ~edge & front & inside & (dist > m)
        return cand, interior

    def bound_points(self, per_edge: int = 16):
        """Points along every edge, pushed 0.1 % outward from the centroid."""
        s = np.linspace(0.0, 1.0, per_edge, endpoint=False)
        a, b = self.v, np.roll(self.v, -1, axis=1)
        pts = a[:, :, None] + s[None, None, :, None] * (b - a)[:, :, None]
        pts = pts.reshape(len(self.v), -1, 3)
        pts = self.o[:, None] + 1.001 * (pts - self.o[:, None])
        return pts, np.zeros(len(self.v), bool)
