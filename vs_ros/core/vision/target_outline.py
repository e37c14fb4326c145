"""
Where the target should appear: the desired image of a target model, as overlay shapes.

The helpers here project a target's geometry at a pose ``cTo`` through any
central camera model into :class:`~.overlay.Shapes` in pixels — the "goal"
drawn on the overlay; each kind's ``view.outline`` (``kinds/<kind>/view.py``)
uses them, and :func:`vs_ros.core.kinds.target_shapes` dispatches on the
kind (this module knows no kind).  Curves are sampled in 3D and each
sample projected, so a straight line or a circle keeps its true (bent) image
in a fish-eye or catadioptric camera; samples the camera does not image are
NaN (gaps in the drawing).  A sphere's outline is its rim circle, the circle
of tangency of the cone from the camera centre (thesis §2.3: centre
``O (1 − R²/‖O‖²)``, radius ``R √(1 − R²/‖O‖²)``, normal ``O/‖O‖``).

The target is duck-typed (``kind``, ``camera_points``, ``line_points``,
``circle_in_camera``, ``polygon_in_camera``, ``sphere_in_camera``, as
:class:`vs_ros.core.kinds.base.target.Target` offers).
"""

from __future__ import annotations

import numpy as np

from .overlay import Shapes
from ..geometry.vectors import cross

#: samples per drawn curve (circles, rims) and per straight edge
CIRCLE_SAMPLES = 72
EDGE_SAMPLES = 12


def project_where_seen(camera, P: np.ndarray) -> np.ndarray:
    """Pixels ``(..., 2)`` of camera-frame points, NaN where the camera does not image them."""
    P = np.asarray(P, dtype=float)
    flat = P.reshape(-1, 3)
    uv = np.full((flat.shape[0], 2), np.nan)
    ok = np.isfinite(flat).all(axis=1)
    if ok.any():
        seen = np.zeros(flat.shape[0], dtype=bool)
        seen[ok] = camera.sees(flat[ok])
        if seen.any():
            uv[seen] = camera.project(flat[seen])
    return uv.reshape(P.shape[:-1] + (2,))


def circle_samples(centre, normal, radius: float, n: int = CIRCLE_SAMPLES) -> np.ndarray:
    """Return ``n`` points ``(n, 3)`` on the circle (centre, unit normal, radius)."""
    c = np.asarray(centre, dtype=float)
    k = np.asarray(normal, dtype=float)
    k = k / np.linalg.norm(k)
    a = cross(k, [1.0, 0.0, 0.0])
    if np.linalg.norm(a) < 1e-6:
        a = cross(k, [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    b = cross(k, a)
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return c + radius * (np.cos(t)[:, None] * a + np.sin(t)[:, None] * b)


def segment_samples(P0, P1, n: int = EDGE_SAMPLES) -> np.ndarray:
    """Return ``n + 1`` points ``(n + 1, 3)`` from P0 to P1."""
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    return (1.0 - t) * np.asarray(P0, dtype=float) + t * np.asarray(P1, dtype=float)


def sphere_rim(cO, R: float) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Rim circle ``(centre, normal, radius)`` of a sphere seen from the origin; None if inside."""
    cO = np.asarray(cO, dtype=float)
    d2 = float(cO @ cO)
    if not d2 > R * R:
        return None
    f = 1.0 - R * R / d2
    return cO * f, cO / np.sqrt(d2), R * np.sqrt(f)


def sphere_outline(camera, cO, R: float) -> Shapes:
    """Return the silhouette (image of the rim circle) and centre of a camera-frame sphere."""
    rim = sphere_rim(cO, R)
    if rim is None:
        return Shapes()
    uv = project_where_seen(camera, circle_samples(*rim))
    centre = project_where_seen(camera, np.asarray(cO, dtype=float)[None])
    return Shapes(centre, ('sphere',), [uv], [True], ['sphere'])


def distorted(shapes: Shapes, k, d) -> Shapes:
    """
    Move ideal pinhole pixels of ``K`` onto a distorted image (OpenCV ``d``, plumb_bob …).

    The inverse of :func:`vs_ros.core.cameras.camera_info.undistort_pixels`:
    the goal of a camera whose measurements are undistorted is drawn where it
    appears in the raw image.  Ellipses are moved by their centre only.
    """
    import cv2
    K = np.asarray(k, dtype=float).reshape(3, 3)
    d = np.asarray(d, dtype=float)

    def move(uv):
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        out = np.full_like(uv, np.nan)
        ok = np.isfinite(uv).all(axis=1)
        if ok.any():
            x = np.linalg.solve(K, np.column_stack([uv[ok], np.ones(ok.sum())]).T).T
            pts, _ = cv2.projectPoints(x.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, d)
            out[ok] = pts.reshape(-1, 2)
        return out

    ells = [tuple(move(e[:2])[0]) + tuple(e[2:]) for e in shapes.ellipses]
    return Shapes(move(shapes.points), shapes.point_labels, [move(c) for c in shapes.curves],
                  shapes.curve_closed, shapes.curve_labels, ells, shapes.ellipse_labels,
                  shapes.lost)
