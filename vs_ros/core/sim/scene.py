"""
Scene objects with exact geometry, and what each looks like from a camera pose.

Every object is defined by coordinates in the world/object frame ``o``; a
camera at pose ``oTc`` sees ``cP = cTo @ oP`` with ``cTo = inv(oTc)``.  Each
object offers ``in_camera(oTc)`` (the 3D quantities the feature library needs)
and ``ground_truth(camera, oTc)`` (those plus their exact image and spherical
image).  Rendering is in :mod:`vs_ros.core.sim.render`; the ray-cast shapes
each object is drawn with come from ``primitives(oTc)``.

Default grey levels (mono8), chosen so the marks are told from the sphere by
intensity: background 0 (renderer), points 255 (renderer ``foreground``),
sphere body 160, sphere marks 255, lines, circles and polygons 255.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vs_ros.core.cameras.base import CameraModel
from vs_ros.core.geometry.se3 import inv

from .primitives import Annuli, Balls, Capsules, Polygons
from ..geometry.vectors import cross

__all__ = [
    'PointSet', 'Sphere', 'CCSphere', 'SpecialSphere', 'Line3D', 'Circle3D', 'Polygon3D',
    'Scene', 'PointsTruth', 'SphereTruth', 'MarkedSphereTruth', 'LineTruth', 'CircleTruth',
    'PolygonTruth',
    'sphere_conic', 'circle_conic', 'conic_ellipse', 'SPHERE_INTENSITY', 'MARK_INTENSITY',
]

SPHERE_INTENSITY = 160
MARK_INTENSITY = 255
LINE_INTENSITY = 255


# --- helpers ------------------------------------------------------------------
def _vec3(x, name: str) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.shape != (3,) or not np.all(np.isfinite(x)):
        raise ValueError(f'{name} must be 3 finite values, got {x}')
    return x.copy()


def _positive(x, name: str) -> float:
    x = float(x)
    if not np.isfinite(x) or x <= 0:
        raise ValueError(f'{name} must be positive and finite, got {x}')
    return x


def _intensity(x, name: str = 'intensity'):
    if x is None:
        return None
    x = float(x)
    if not 0 <= x <= 255:
        raise ValueError(f'{name} must be in [0, 255], got {x}')
    return x


def _to_camera(oTc, P_o: np.ndarray) -> np.ndarray:
    """World points ``(N, 3)`` into the camera frame of pose ``oTc``."""
    oTc = np.asarray(oTc, dtype=float)
    if oTc.shape != (4, 4) or not np.all(np.isfinite(oTc)):
        raise ValueError(f'oTc must be a finite 4x4 pose, got shape {oTc.shape}')
    cTo = inv(oTc)
    return P_o @ cTo[:3, :3].T + cTo[:3, 3]


def _project_where_seen(camera: CameraModel, P: np.ndarray):
    """Pixels of the points the camera images (NaN elsewhere) and the ``sees`` mask."""
    P = np.atleast_2d(P)
    seen = camera.sees(P)
    uv = np.full(P.shape[:-1] + (2,), np.nan)
    if np.any(seen):
        uv[seen] = camera.project(P[seen])
    return uv, seen


def _unit(P: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(P, axis=-1, keepdims=True)
    if np.any(n <= 0):
        raise ValueError('a point coincides with the camera centre: no spherical projection')
    return P / n


def conic_ellipse(e) -> dict | None:
    """
    Centre, area and centred normalised moments of ``e0x²+e1y²+2e2xy+2e3x+2e4y+e5 = 0``.

    Coefficients in the order of thesis (2.41)/(2.55).  With ``A = [[e0, e2],
    [e2, e1]]``, ``b = (e3, e4)``: centre ``g = −A⁻¹b``; the ellipse is
    ``(x−g)ᵀ A (x−g) = k``, ``k = bᵀA⁻¹b − e5``; area ``π k/√det A``; moments
    ``[[n20, n11], [n11, n02]] = k A⁻¹/4``.  Returns None if it is not a
    real ellipse (hyperbola/parabola: the image is unbounded).
    """
    e0, e1, e2, e3, e4, e5 = (float(v) for v in e)
    A = np.array([[e0, e2], [e2, e1]])
    if np.linalg.det(A) <= 0:
        return None
    if e0 < 0:
        A, e3, e4, e5 = -A, -e3, -e4, -e5
    b = np.array([e3, e4])
    Ainv = np.linalg.inv(A)
    g = -Ainv @ b
    k = float(b @ Ainv @ b - e5)
    if k <= 0:
        return None
    N = k * Ainv / 4.0
    return {'center': g, 'area': float(np.pi * k / np.sqrt(np.linalg.det(A))),
            'n20': float(N[0, 0]), 'n11': float(N[0, 1]), 'n02': float(N[1, 1])}


def sphere_conic(cO, R: float, xi: float = 0.0) -> np.ndarray:
    """
    Metric image conic of a sphere under the unified model (thesis 2.55; ξ = 0 is 2.41).

    ``H = K_O + ξO_z``, ``K_O = √(‖O‖² − R²)``; (2.41) is (2.55) at ξ = 0 up
    to the overall sign, which does not change the curve.
    """
    Ox, Oy, Oz = (float(v) for v in cO)
    K = np.sqrt(Ox * Ox + Oy * Oy + Oz * Oz - R * R)
    H = K + xi * Oz
    q = xi * xi - 1.0
    return np.array([H * H + q * Ox * Ox, H * H + q * Oy * Oy, q * Ox * Oy,
                     Ox * (q * Oz - xi * H), Oy * (q * Oz - xi * H),
                     H * H + q * Oz * Oz - 2.0 * xi * Oz * H])


def circle_conic(cO, n_plane, R: float) -> np.ndarray:
    """
    Perspective image conic of a 3D circle (thesis 2.109, with e5 = n_z²K + 1 − 2n_zO_z).

    ``n = n_P/(n_P·O)`` is the plane ``n·P = 1`` (digest §3.5; the printed
    ``2n_yO_z`` in e5 is a typo).  Needs a plane not through the camera centre.
    """
    O = np.asarray(cO, dtype=float)  # noqa: E741
    nP = np.asarray(n_plane, dtype=float)
    d = float(nP @ O)
    if abs(d) < 1e-12:
        raise ValueError('circle plane passes through the camera centre: degenerate image')
    nx, ny, nz = nP / d
    Ox, Oy, Oz = O
    K = float(O @ O - R * R)
    return np.array([nx * nx * K + 1 - 2 * nx * Ox, ny * ny * K + 1 - 2 * ny * Oy,
                     nx * ny * K - ny * Ox - nx * Oy, nx * nz * K - nz * Ox - nx * Oz,
                     ny * nz * K - nz * Oy - ny * Oz, nz * nz * K + 1 - 2 * nz * Oz])


def _pixel_ellipse(camera: CameraModel, e) -> dict | None:
    """:func:`conic_ellipse` of a metric conic, converted to pixels (thesis 3.8 inverse)."""
    ell = conic_ellipse(e)
    if ell is None:
        return None
    k = camera.intrinsics
    gu, gv, n20, n11, n02 = camera.moments_to_pixel(ell['center'][0], ell['center'][1],
                                                    ell['n20'], ell['n11'], ell['n02'])
    return {'center': np.array([gu, gv]), 'area': ell['area'] * k.fu * k.fv,
            'n20': n20, 'n11': n11, 'n02': n02}


# --- ground-truth records -------------------------------------------------------
@dataclass(frozen=True)
class PointsTruth:
    """Exact image of a point set: ``cP``, pixels ``uv`` (NaN if not imaged), masks, ``p_s``."""

    cP: np.ndarray
    uv: np.ndarray
    imaged: np.ndarray
    visible: np.ndarray
    p_s: np.ndarray


@dataclass(frozen=True)
class SphereTruth:
    """
    Sphere ``cO``, R; its spherical image ``o_s``, ``r = R/‖O‖`` (thesis 2.45–2.50).

    ``s_n1 = cO/R`` is the thesis's feature (2.52).

    ``ellipse``: analytic silhouette in pixels (centre, area, n20, n11, n02)
    when the camera has a unified/perspective ``xi`` and the image is a
    bounded ellipse; None otherwise (e.g. fish-eye).
    """

    cO: np.ndarray
    R: float
    o_s: np.ndarray
    r: float
    s_n1: np.ndarray
    center_uv: np.ndarray
    ellipse: dict | None


@dataclass(frozen=True)
class MarkedSphereTruth:
    """A marked sphere: the sphere, its marks (P1 and P3 or P2) and ``cR_o`` (thesis 3.13/3.16)."""

    sphere: SphereTruth
    marks: PointsTruth
    cRo: np.ndarray
    cTo: np.ndarray


@dataclass(frozen=True)
class LineTruth:
    """
    A 3D line in the camera frame: two points, unit direction, image of the endpoints.

    ``normal``: unit normal of the interpretation plane through the camera
    centre, ``cP0 × u`` normalised (thesis §2.2).
    """

    cP0: np.ndarray
    cP1: np.ndarray
    u: np.ndarray
    normal: np.ndarray
    uv: np.ndarray
    imaged: np.ndarray


@dataclass(frozen=True)
class CircleTruth:
    """A 3D circle in the camera frame: centre, unit plane normal, radius, conic (2.109)."""

    cO: np.ndarray
    normal: np.ndarray
    R: float
    center_uv: np.ndarray
    ellipse: dict | None


@dataclass(frozen=True)
class PolygonTruth:
    """A planar polygon in the camera frame: vertices (N, 3), their pixels, and ``imaged``."""

    cP: np.ndarray
    uv: np.ndarray
    imaged: np.ndarray


# --- objects ------------------------------------------------------------------
class PointSet:
    """Points of the world/object frame, drawn as dots (image discs or small 3D spheres)."""

    def __init__(self, points_o, radius: float = 0.02, intensity=None):
        """``points_o`` (N, 3) in metres; ``radius`` of each 3D ball for 'sphere' dots."""
        P = np.array(points_o, dtype=float)
        if P.ndim != 2 or P.shape[1] != 3 or len(P) == 0:
            raise ValueError(f'points_o must have shape (N, 3), N >= 1, got {P.shape}')
        if not np.all(np.isfinite(P)):
            raise ValueError('points_o must be finite')
        self.points_o = P
        self.radius = _positive(radius, 'radius')
        self.intensity = _intensity(intensity)

    def __len__(self) -> int:
        """Return the number of points."""
        return len(self.points_o)

    @classmethod
    def square(cls, side: float = 1.0, **kw) -> 'PointSet':
        """
        Square of the J⊕ paper (L §3.2): centred at the origin in z = 0, normal +z.

        Corner order (fixed): ``(−a, +a), (+a, +a), (+a, −a), (−a, −a)`` with
        ``a = side/2`` — the same order as the thesis's Table 3.1 CS set.
        """
        a = _positive(side, 'side') / 2.0
        return cls([[-a, a, 0.0], [a, a, 0.0], [a, -a, 0.0], [-a, -a, 0.0]], **kw)

    @classmethod
    def table_3_1(cls, name: str, **kw) -> 'PointSet':
        """Point sets of thesis Table 3.1 (object frame, m): 'CS', 'CA', 'NS' or 'NA'."""
        try:
            pts = TABLE_3_1[name.upper()]
        except (KeyError, AttributeError):
            raise ValueError(f'unknown Table 3.1 set {name!r}; use one of {sorted(TABLE_3_1)}')
        return cls(pts, **kw)

    @classmethod
    def cs(cls, **kw) -> 'PointSet':
        """Coplanar symmetric set (thesis Table 3.1)."""
        return cls.table_3_1('CS', **kw)

    @classmethod
    def ca(cls, **kw) -> 'PointSet':
        """Coplanar asymmetric set (thesis Table 3.1)."""
        return cls.table_3_1('CA', **kw)

    @classmethod
    def ns(cls, **kw) -> 'PointSet':
        """Non-coplanar symmetric set (thesis Table 3.1)."""
        return cls.table_3_1('NS', **kw)

    @classmethod
    def na(cls, **kw) -> 'PointSet':
        """Non-coplanar asymmetric set (thesis Table 3.1)."""
        return cls.table_3_1('NA', **kw)

    def points_in_camera(self, oTc) -> np.ndarray:
        """``cP = cTo oP`` for every point, ``(N, 3)``."""
        return _to_camera(oTc, self.points_o)

    in_camera = points_in_camera

    def transformed(self, T) -> 'PointSet':
        """Return a copy moved by the rigid transform ``T`` (new ``oP = T @ oP``)."""
        P = self.points_o @ np.asarray(T, dtype=float)[:3, :3].T + np.asarray(T)[:3, 3]
        return PointSet(P, self.radius, self.intensity)

    def primitives(self, oTc, foreground: float = 255.0):
        """Balls of ``radius`` at the points (used by the 'sphere' dot mode)."""
        cP = self.points_in_camera(oTc)
        val = foreground if self.intensity is None else self.intensity
        return [Balls(cP, np.full(len(cP), self.radius), np.full(len(cP), val))]

    def ground_truth(self, camera: CameraModel, oTc) -> PointsTruth:
        """Exact projections; ``visible`` = imaged and inside the image (occlusion: renderer)."""
        cP = self.points_in_camera(oTc)
        uv, seen = _project_where_seen(camera, cP)
        inside = seen & camera.in_image(np.where(seen[:, None], uv, -1e9))
        return PointsTruth(cP, uv, seen, inside, _unit(cP))


#: thesis Table 3.1 (columns CS, CA, NS, NA; rows P0..P3), object frame, metres
TABLE_3_1 = {
    'CS': [[-.10, .10, .30], [.10, .10, .30], [.10, -.10, .30], [-.10, -.10, .30]],
    'CA': [[-.10, .10, .30], [.05, .08, .30], [.35, -.45, .30], [-.01, -.25, .30]],
    'NS': [[-.10, .10, .15], [.10, .10, .20], [.10, -.10, .25], [-.10, -.10, .30]],
    'NA': [[-.10, .10, .15], [.05, .08, .20], [.35, -.45, .25], [-.01, -.25, .30]],
}


class Sphere:
    """Sphere S(O, R) (thesis §2.3), drawn with its exact silhouette."""

    def __init__(self, center_o, radius: float, intensity=SPHERE_INTENSITY):
        """Centre in the world frame (m), radius R (m), grey level."""
        self.center_o = _vec3(center_o, 'center_o')
        self.radius = _positive(radius, 'radius')
        self.intensity = _intensity(intensity)

    def in_camera(self, oTc) -> tuple[np.ndarray, float]:
        """``(cO, R)``."""
        return _to_camera(oTc, self.center_o[None])[0], self.radius

    def primitives(self, oTc, foreground: float = 255.0):
        """One ball."""
        cO, R = self.in_camera(oTc)
        return [Balls(cO[None], np.array([R]), np.array([self.intensity]))]

    def _truth(self, camera: CameraModel, cO: np.ndarray) -> SphereTruth:
        R = self.radius
        d = float(np.linalg.norm(cO))
        if d <= R:
            raise ValueError('the camera is inside the sphere: no image')
        o_s = cO / d
        uv, seen = _project_where_seen(camera, cO[None])
        ellipse = None
        xi = getattr(camera, 'xi', None)
        if xi is not None and camera.name in ('perspective', 'unified'):
            ellipse = _pixel_ellipse(camera, sphere_conic(cO, R, float(xi)))
            if ellipse is not None and not (np.all(camera.sees(_cone_rim(o_s, R / d)))):
                ellipse = None      # part of the silhouette is not imaged
        return SphereTruth(cO, R, o_s, R / d, cO / R, uv[0], ellipse)

    def ground_truth(self, camera: CameraModel, oTc) -> SphereTruth:
        """``cO``, R, ``o_s``, r, ``s_n1`` and the analytic silhouette ellipse if any."""
        return self._truth(camera, self.in_camera(oTc)[0])


def _cone_rim(axis: np.ndarray, sin_half: float, n: int = 64) -> np.ndarray:
    """Sample unit vectors on the rim of the cone of half-angle asin(sin_half)."""
    a = axis / np.linalg.norm(axis)
    e1 = cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = cross(a, e1)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    c = np.sqrt(max(1.0 - sin_half ** 2, 0.0))
    return c * a + sin_half * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)


class _MarkedSphere:
    """Sphere + marks on/near its surface; the object frame has its origin at O."""

    def __init__(self, radius: float, marks_o: np.ndarray, pose_o, mark_radius, intensity,
                 mark_intensity):
        self.radius = _positive(radius, 'radius')
        T = np.eye(4) if pose_o is None else np.asarray(pose_o, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise ValueError('pose_o must be a finite 4x4 pose')
        self.oTobj = T
        self.marks_obj = np.asarray(marks_o, dtype=float)
        self.mark_radius = (0.1 * self.radius if mark_radius is None
                            else _positive(mark_radius, 'mark_radius'))
        self.sphere = Sphere(T[:3, 3], self.radius, intensity)
        self.mark_intensity = _intensity(mark_intensity, 'mark_intensity')

    @property
    def marks_o(self) -> np.ndarray:
        """Return the marks in the world frame."""
        return self.marks_obj @ self.oTobj[:3, :3].T + self.oTobj[:3, 3]

    def primitives(self, oTc, foreground: float = 255.0):
        """Return the sphere ball and one small ball per mark (grey ``mark_intensity``)."""
        cM = _to_camera(oTc, self.marks_o)
        return self.sphere.primitives(oTc) + [
            Balls(cM, np.full(len(cM), self.mark_radius), np.full(len(cM), self.mark_intensity))]

    def in_camera(self, oTc) -> dict:
        """``cO``, R, the marks' ``cP`` (rows P1, then P3 or P2) and the frame's ``cTo``."""
        cTo = inv(np.asarray(oTc, dtype=float)) @ self.oTobj
        cO, R = self.sphere.in_camera(oTc)
        return {'cO': cO, 'R': R, 'cP': _to_camera(oTc, self.marks_o), 'cTo': cTo}

    def ground_truth(self, camera: CameraModel, oTc) -> MarkedSphereTruth:
        """
        Sphere truth, mark projections, and the object orientation ``cR_o``.

        A mark is ``visible`` only if it is also on the near side of the sphere
        (not hidden by the sphere itself); mark ``uv`` are the projections of
        the mark points themselves.
        """
        g = self.in_camera(oTc)
        s = self.sphere._truth(camera, g['cO'])
        cP = g['cP']
        uv, seen = _project_where_seen(camera, cP)
        inside = seen & camera.in_image(np.where(seen[:, None], uv, -1e9))
        inside &= ~_hidden_by_sphere(cP, g['cO'], self.radius)
        return MarkedSphereTruth(s, PointsTruth(cP, uv, seen, inside, _unit(cP)),
                                 g['cTo'][:3, :3].copy(), g['cTo'])


def _hidden_by_sphere(P: np.ndarray, O: np.ndarray, R: float) -> np.ndarray:  # noqa: E741
    """
    Points whose line of sight from the camera centre enters the sphere before them.

    Points on the surface (within 1e-9 R) use the exact facing test
    ``(P − O)·P < 0`` — visible iff the outward normal faces the camera.
    """
    d = np.linalg.norm(P, axis=-1)
    u = P / d[:, None]
    b = u @ O
    disc = b * b - (O @ O - R * R)
    t_near = b - np.sqrt(np.maximum(disc, 0.0))
    hidden = (disc > 0) & (t_near > 0) & (t_near < d * (1 - 1e-9) - 1e-12)
    on_surface = np.abs(np.linalg.norm(P - O, axis=-1) - R) <= 1e-9 * R
    facing = np.einsum('ij,ij->i', P - O, P) < 0
    return np.where(on_surface, ~facing, hidden)


class CCSphere(_MarkedSphere):
    """
    Cowan's CC sphere (thesis §3.4): sphere + surface point P1 + tangent mark P3.

    Object frame (matches the pose recovery of thesis 3.13, G.1): origin at
    O; ``z_o`` points from P1 to O (``r3 = (cO − cP1)/R``), so
    ``oP1 = (0, 0, −R)``; ``y_o`` is the tangent direction P1→P3, so
    ``oP3 = (0, tangent_length, −R)`` and ``OP1 ⊥ P1P3``.  ``pose_o`` places
    this frame in the world (default identity).  Both marks are drawn as small
    balls of ``mark_radius`` (default R/10); P1's ball is half sunk in the
    sphere.
    """

    def __init__(self, radius: float, tangent_length: float | None = None, pose_o=None,
                 mark_radius=None, intensity=SPHERE_INTENSITY, mark_intensity=MARK_INTENSITY):
        """Sphere radius R, |P1P3| (default R/2), frame pose in the world."""
        R = _positive(radius, 'radius')
        d = 0.5 * R if tangent_length is None else _positive(tangent_length, 'tangent_length')
        super().__init__(R, [[0.0, 0.0, -R], [0.0, d, -R]], pose_o, mark_radius, intensity,
                         mark_intensity)


class SpecialSphere(_MarkedSphere):
    """
    The thesis's "special sphere" (§3.4.2): sphere + two surface marks P1, P2.

    Object frame (matches thesis 3.16 with ``a12 = cP1 − cP2``): origin at O,
    ``oP1 = (0, 0, −R)``; ``oP2 = R(0, −sin β, −cos β)`` with ``β`` the angle
    P1-O-P2 (default 45°), so ``P1 − P2`` has a positive ``y_o`` component.
    """

    def __init__(self, radius: float, angle: float = np.pi / 4, pose_o=None, mark_radius=None,
                 intensity=SPHERE_INTENSITY, mark_intensity=MARK_INTENSITY):
        """Sphere radius R, mark separation angle β ∈ (0, π), frame pose in the world."""
        R = _positive(radius, 'radius')
        b = float(angle)
        if not 0 < b < np.pi:
            raise ValueError(f'angle must be in (0, pi), got {angle}')
        super().__init__(R, [[0.0, 0.0, -R], [0.0, -R * np.sin(b), -R * np.cos(b)]], pose_o,
                         mark_radius, intensity, mark_intensity)


class Line3D:
    """
    A straight line through ``point_o`` along ``direction_o``, drawn as a finite tube.

    Drawn from ``point_o − length/2·u`` to ``point_o + length/2·u`` as a
    capsule of diameter ``width`` (m).
    """

    def __init__(self, point_o, direction_o, length: float = 1.0, width: float = 0.01,
                 intensity=LINE_INTENSITY):
        """Point (m), direction (normalised here), drawn length and width (m)."""
        self.point_o = _vec3(point_o, 'point_o')
        u = _vec3(direction_o, 'direction_o')
        n = np.linalg.norm(u)
        if n < 1e-12:
            raise ValueError('direction_o must be non-zero')
        self.direction_o = u / n
        self.length = _positive(length, 'length')
        self.width = _positive(width, 'width')
        self.intensity = _intensity(intensity)

    @property
    def endpoints_o(self) -> np.ndarray:
        """Return the two ends of the drawn segment, (2, 3)."""
        h = 0.5 * self.length * self.direction_o
        return np.stack([self.point_o - h, self.point_o + h])

    def in_camera(self, oTc) -> tuple[np.ndarray, np.ndarray]:
        """Two points of the line in the camera frame (the drawn segment's ends)."""
        E = _to_camera(oTc, self.endpoints_o)
        return E[0], E[1]

    def primitives(self, oTc, foreground: float = 255.0):
        """One capsule."""
        P0, P1 = self.in_camera(oTc)
        return [Capsules(P0[None], P1[None], np.array([self.width / 2]),
                         np.array([self.intensity]))]

    def ground_truth(self, camera: CameraModel, oTc) -> LineTruth:
        """Endpoints, direction and interpretation-plane normal in the camera frame."""
        P0, P1 = self.in_camera(oTc)
        u = (P1 - P0) / np.linalg.norm(P1 - P0)
        n = cross(P0, u)
        nn = np.linalg.norm(n)
        if nn < 1e-12:
            raise ValueError('the line passes through the camera centre')
        uv, seen = _project_where_seen(camera, np.stack([P0, P1]))
        return LineTruth(P0, P1, u, n / nn, uv, seen)


class Circle3D:
    """A 3D circle (thesis §2.5): centre, plane normal, radius; a ring of width w or a disc."""

    def __init__(self, center_o, normal_o, radius: float, width: float | None = 0.01,
                 filled: bool = False, intensity=LINE_INTENSITY):
        """Draw the disc if ``filled``, otherwise a planar ring ``R ± width/2``."""
        self.center_o = _vec3(center_o, 'center_o')
        n = _vec3(normal_o, 'normal_o')
        if np.linalg.norm(n) < 1e-12:
            raise ValueError('normal_o must be non-zero')
        self.normal_o = n / np.linalg.norm(n)
        self.radius = _positive(radius, 'radius')
        self.filled = bool(filled)
        if not self.filled:
            self.width = _positive(width, 'width')
            if self.width >= 2 * self.radius:
                raise ValueError('ring width must be < 2 radius (use filled=True)')
        else:
            self.width = 0.0
        self.intensity = _intensity(intensity)

    def in_camera(self, oTc) -> tuple[np.ndarray, np.ndarray, float]:
        """``(cO, n, R)``: centre, unit plane normal, radius in the camera frame."""
        cO = _to_camera(oTc, self.center_o[None])[0]
        cTo = inv(np.asarray(oTc, dtype=float))
        return cO, cTo[:3, :3] @ self.normal_o, self.radius

    def primitives(self, oTc, foreground: float = 255.0):
        """One planar annulus (inner radius 0 for a disc)."""
        cO, n, R = self.in_camera(oTc)
        r_in = 0.0 if self.filled else R - self.width / 2
        r_out = R if self.filled else R + self.width / 2
        return [Annuli(cO[None], n[None], np.array([r_in]), np.array([r_out]),
                       np.array([self.intensity]))]

    def ground_truth(self, camera: CameraModel, oTc) -> CircleTruth:
        """Centre, normal, radius; the perspective ellipse (2.109) for a pinhole camera."""
        cO, n, R = self.in_camera(oTc)
        uv, _ = _project_where_seen(camera, cO[None])
        ellipse = None
        if camera.name == 'perspective' and abs(n @ cO) > 1e-12:
            ellipse = _pixel_ellipse(camera, circle_conic(cO, n, R))
        return CircleTruth(cO, n, R, uv[0], ellipse)


class Polygon3D:
    """A filled planar polygon: vertices (N >= 3, 3) of the object frame, in boundary order."""

    def __init__(self, vertices_o, intensity=LINE_INTENSITY):
        """Check the polygon is planar, simple and of non-zero area."""
        V = np.array(vertices_o, dtype=float)
        if V.ndim != 2 or V.shape[1] != 3 or len(V) < 3 or not np.all(np.isfinite(V)):
            raise ValueError(f'polygon vertices must be finite (N >= 3, 3), got {V.shape}')
        _check_simple(Polygons(V, [0.0]).uv[0])      # also checks planarity and area
        self.vertices_o = V
        self.intensity = _intensity(intensity)

    def __len__(self) -> int:
        """Return the number of vertices."""
        return len(self.vertices_o)

    def in_camera(self, oTc) -> np.ndarray:
        """Return the vertices (N, 3) in the camera frame."""
        return _to_camera(oTc, self.vertices_o)

    def primitives(self, oTc, foreground: float = 255.0):
        """One filled planar polygon."""
        return [Polygons(self.in_camera(oTc)[None], np.array([self.intensity]))]

    def ground_truth(self, camera: CameraModel, oTc) -> PolygonTruth:
        """Camera-frame vertices and their pixels (NaN where not imaged)."""
        P = self.in_camera(oTc)
        uv, seen = _project_where_seen(camera, P)
        return PolygonTruth(P, uv, seen)


def _check_simple(uv: np.ndarray) -> None:
    """Raise ValueError when two non-adjacent edges of the 2D polygon ``uv`` intersect."""
    n = len(uv)

    def orient(p, q, r):
        return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

    for i in range(n):
        a, b = uv[i], uv[(i + 1) % n]
        for j in range(i + 1, n):
            if j == i or (j + 1) % n == i or j == (i + 1) % n:
                continue
            c, d = uv[j], uv[(j + 1) % n]
            if (orient(a, b, c) * orient(a, b, d) < 0) and (orient(c, d, a) * orient(c, d, b) < 0):
                raise ValueError(f'the polygon is not simple: edges {i} and {j} cross')


@dataclass
class Scene:
    """An ordered collection of scene objects (with ``primitives`` and ``ground_truth``)."""

    objects: list = field(default_factory=list)

    def add(self, obj) -> int:
        """Append an object; return its index (the order of ``ground_truth`` results)."""
        if not (hasattr(obj, 'primitives') and hasattr(obj, 'ground_truth')):
            raise ValueError(f'{type(obj).__name__} is not a scene object')
        self.objects.append(obj)
        return len(self.objects) - 1

    def __post_init__(self):
        """Validate the initial objects."""
        objs, self.objects = list(self.objects), []
        for o in objs:
            self.add(o)

    def __len__(self) -> int:
        """Return the number of objects."""
        return len(self.objects)

    def __iter__(self):
        """Iterate over the objects."""
        return iter(self.objects)
