"""
Ellipses refined from sub-pixel grey-level edge points: partial occlusion and the image border.

:func:`refine_ellipse` starts from a predicted ellipse (the blob's own fit,
or the last frame's) and, at ``samples`` points around it, searches along
the ellipse's normal for the strongest step of the expected polarity
(bright inside → dark outside for ``polarity='bright'``); the edge is the
centroid of that step's derivative (exact for any symmetric blur of a step,
as in :mod:`.tags`).  Samples whose search leaves the image are dropped —
the border is not the object's edge — and so are weak steps (an occluder of
the other polarity, or none).  The ellipse is then refitted to the points
(``cv2.fitEllipseDirect``, Fitzgibbon's direct least squares) with
rejection of points farther than 3 robust sigmas (MAD) of the geometric
residual — an occluder's edge of the same polarity — and the search is
repeated around the refitted ellipse.  The moments of the filled ellipse
are thesis (B.12): ``n20 = (a² cos²θ + b² sin²θ) / 4`` …, the inputs of the
sphere features (2.56)–(2.58).

Pixel convention: the project's (pixel centres at integers).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ['EllipseEdges', 'ellipse_moments', 'refine_ellipse']

_STEP = 0.25        # profile sampling step along the normal (px)


@dataclass(frozen=True)
class EllipseEdges:
    """
    A refined ellipse: centre ``(u, v)``, semi-axes ``(a, b)``, angle of ``a`` (rad).

    ``points`` the inlier edge points (K, 2); ``coverage`` the fraction of
    the ellipse's perimeter (by sample angle) that has an inlier point — the
    visible, unoccluded part; ``rms`` the inliers' RMS distance to the
    ellipse (px).
    """

    centre: np.ndarray
    axes: tuple[float, float]
    angle: float
    points: np.ndarray
    coverage: float
    rms: float

    @property
    def moments(self) -> tuple[float, float, float, float, float]:
        """Return ``(gu, gv, n20, n11, n02)`` of the filled ellipse (thesis B.12)."""
        return ellipse_moments(self.centre, self.axes, self.angle)


def ellipse_moments(centre, axes, angle) -> tuple[float, float, float, float, float]:
    """``(gu, gv, n20, n11, n02)`` of a filled ellipse (thesis B.12: ``n = Σ/4`` of its axes)."""
    a, b = float(axes[0]), float(axes[1])
    c, s = np.cos(angle), np.sin(angle)
    return (float(centre[0]), float(centre[1]), (a * a * c * c + b * b * s * s) / 4.0,
            (a * a - b * b) * s * c / 4.0, (a * a * s * s + b * b * c * c) / 4.0)


def _on_ellipse(centre, axes, angle, t):
    """Points ``(S, 2)`` at parameter ``t`` and their unit outward normals ``(S, 2)``."""
    a, b = axes
    c, s = np.cos(angle), np.sin(angle)
    x, y = a * np.cos(t), b * np.sin(t)
    p = np.column_stack([centre[0] + c * x - s * y, centre[1] + s * x + c * y])
    nx, ny = np.cos(t) / a, np.sin(t) / b                  # gradient of x²/a² + y²/b²
    n = np.column_stack([c * nx - s * ny, s * nx + c * ny])
    return p, n / np.linalg.norm(n, axis=1, keepdims=True)


def _edge_search(img, base, normal, reach, half, sign):
    """
    Sub-pixel edge positions along ``normal`` through ``base`` within ``±reach`` px.

    Returns the points (S, 2), their contrast (grey levels: the step's
    height) and whether the whole search stayed inside the image (S,).
    """
    h, w = img.shape
    off = np.arange(-reach, reach + 1e-9, _STEP)
    pts = base[:, None, :] + off[None, :, None] * normal[:, None, :]
    inside = ((pts[..., 0] >= 0) & (pts[..., 0] <= w - 1)
              & (pts[..., 1] >= 0) & (pts[..., 1] <= h - 1)).all(axis=1)
    m = pts.astype(np.float32)
    prof = cv2.remap(img, m[..., 0], m[..., 1], cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_REPLICATE).astype(float)
    d = sign * (prof[:, :-1] - prof[:, 1:])               # > 0 for the expected step
    mid = 0.5 * (off[:-1] + off[1:])
    k = np.argmax(d, axis=1)
    win = int(round(half / _STEP))
    idx = np.clip(k[:, None] + np.arange(-win, win + 1)[None, :], 0, d.shape[1] - 1)
    dd = np.clip(np.take_along_axis(d, idx, axis=1), 0.0, None)
    contrast = dd.sum(axis=1)
    with np.errstate(invalid='ignore', divide='ignore'):
        pos = (dd * mid[idx]).sum(axis=1) / contrast
    pos = np.where(np.isfinite(pos), pos, 0.0)
    return base + pos[:, None] * normal, contrast, inside


def _noise(img, centre, a):
    """Robust grey-level noise sigma around the ellipse (MAD of horizontal differences)."""
    h, w = img.shape
    r = int(np.ceil(a)) + 4
    u0, u1 = max(int(centre[0]) - r, 0), min(int(centre[0]) + r + 1, w)
    v0, v1 = max(int(centre[1]) - r, 0), min(int(centre[1]) + r + 1, h)
    patch = img[v0:v1, u0:u1]
    if patch.shape[0] < 1 or patch.shape[1] < 2:
        return 1.0
    return 1.4826 * float(np.median(np.abs(np.diff(patch, axis=1)))) / np.sqrt(2.0) + 0.1


def _residuals(pts, centre, axes, angle):
    """Approximate geometric distances (px) of points to an ellipse (Sampson-like)."""
    a, b = axes
    c, s = np.cos(angle), np.sin(angle)
    du, dv = pts[:, 0] - centre[0], pts[:, 1] - centre[1]
    x, y = c * du + s * dv, -s * du + c * dv
    f = (x / a) ** 2 + (y / b) ** 2 - 1.0
    g = 2.0 * np.hypot(x / a ** 2, y / b ** 2)
    return f / np.maximum(g, 1e-12)


def refine_ellipse(gray: np.ndarray, centre, axes, angle: float, polarity: str = 'bright',
                   samples: int = 0, reach: float = 0.0, iterations: int = 3,
                   min_contrast: float = 0.0, min_coverage: float = 0.3) -> EllipseEdges | None:
    """
    Refine the predicted ellipse on ``gray`` (module docstring); None when it cannot be fitted.

    ``samples`` points around it (0 = one per 2 px of perimeter, 24–360);
    ``reach`` the search half-length along each normal (px; 0 = 15 % of the
    smaller semi-axis, 2–15 px); ``min_contrast`` the smallest step kept
    (grey levels, 0 = a third of the median step; steps under 6 noise
    sigmas of the image around the ellipse are never kept); None when fewer than
    ``min_coverage`` of the perimeter keeps an inlier point or the fit fails.
    """
    img = np.asarray(gray)
    if img.ndim != 2 or img.size == 0:
        raise ValueError(f'ellipse refinement needs a 2-D grey image, got shape {img.shape}')
    img = img.astype(np.float32)
    if polarity not in ('bright', 'dark'):
        raise ValueError(f"polarity must be 'bright' or 'dark', got {polarity!r}")
    centre = np.asarray(centre, dtype=float).reshape(2)
    a, b = (float(x) for x in axes)
    if not (np.isfinite(centre).all() and np.isfinite([a, b, angle]).all() and a > 0 and b > 0):
        raise ValueError(f'predicted ellipse must be finite with positive axes, got '
                         f'{centre}, {axes}, {angle}')
    sign = 1.0 if polarity == 'bright' else -1.0
    perim = np.pi * (3 * (a + b) - np.sqrt((3 * a + b) * (a + 3 * b)))     # Ramanujan
    n = int(samples) or int(np.clip(perim / 2.0, 24, 360))
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    noise = _noise(img, centre, max(a, b))
    fit = None
    for it in range(int(iterations)):
        r = reach or float(np.clip(0.15 * min(a, b), 2.0, 15.0))
        if it:
            r = min(r, max(2.0, 4.0 * (fit.rms if fit else 1.0)))
        base, nrm = _on_ellipse(centre, (a, b), angle, t)
        pts, con, inside = _edge_search(img, base, nrm, r, 1.5, sign)
        ok = inside & (con >= 6.0 * noise)                   # a step, not the noise
        if ok.sum() < 6:
            return None
        floor = min_contrast or 0.33 * float(np.median(con[ok]))
        ok &= con >= floor
        if ok.sum() < 6:
            return None
        keep = ok.copy()
        for _ in range(3):                       # refit, reject beyond 3 robust sigmas
            if keep.sum() < 6:
                return None
            (cu, cv), (fw, fh), ang = cv2.fitEllipseDirect(pts[keep].astype(np.float32))
            na, nb, nt = fw / 2.0, fh / 2.0, np.deg2rad(ang)
            if not (np.isfinite([cu, cv, na, nb, nt]).all() and na > 0 and nb > 0):
                return None
            res = _residuals(pts, (cu, cv), (na, nb), nt)
            sig = 1.4826 * float(np.median(np.abs(res[keep]))) + 0.05
            new = ok & (np.abs(res) <= 3.0 * sig)
            if (new == keep).all():
                break
            keep = new
        centre, a, b, angle = np.array([cu, cv]), na, nb, nt
        rms = float(np.sqrt(np.mean(res[keep] ** 2)))
        fit = EllipseEdges(centre, (a, b), angle, pts[keep], float(keep.mean()), rms)
    if fit is None or fit.coverage < min_coverage:
        return None
    return fit
