"""
Straight image lines refined from sub-pixel edge points along the predicted line.

:func:`refine_line` takes a predicted segment (two pixel points, e.g. the
last frame's line or the blob fit of :mod:`.lines`) and, at ``samples``
stations along the whole predicted *line* across the image (not only the
segment: a line partly out of view, or whose end moved, is followed to the
image border), searches along its normal for

* ``mode='step'``: the strongest grey-level step (either polarity, the one
  the majority of stations agree on), at the centroid of its derivative;
* ``mode='ridge'``: a bright stripe (the simulator's lines), at the centroid
  of the profile above its local background.

Stations whose search leaves the image are dropped.  The line is the total
least squares fit of the points (the principal axis of their scatter) with
rejection of points beyond 3 robust sigmas (MAD) — an occluder, clutter —
and the search is repeated around the refitted line.  The visible extent
is the span of the inliers along the line.

Pixel convention: the project's (pixel centres at integers).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ['LineEdges', 'refine_line']

_STEP = 0.25


@dataclass(frozen=True)
class LineEdges:
    """
    A refined line: a point on it, its unit direction, the inliers' extreme points.

    ``ends`` (2, 2) the first and last inlier along ``direction`` (the
    visible segment); ``points`` the inliers (K, 2); ``rms`` their distance
    to the line (px); ``fraction`` the inlier share of the stations inside
    the image.
    """

    point: np.ndarray
    direction: np.ndarray
    ends: np.ndarray
    points: np.ndarray
    rms: float
    fraction: float

    def distance(self, uv) -> np.ndarray:
        """Return the signed distances (px) of points ``(K, 2)`` to the line."""
        n = np.array([-self.direction[1], self.direction[0]])
        return (np.asarray(uv, dtype=float).reshape(-1, 2) - self.point) @ n


def _clip_to_image(p, d, w, h):
    """Return the interval ``[t0, t1]`` of ``p + t d`` inside the image, or None."""
    lo, hi = -np.inf, np.inf
    for k, size in ((0, w), (1, h)):
        if abs(d[k]) < 1e-12:
            if not 0 <= p[k] <= size - 1:
                return None
            continue
        a, b = (0 - p[k]) / d[k], (size - 1 - p[k]) / d[k]
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    return (lo, hi) if hi > lo else None


def _search(img, base, normal, reach, mode):
    """Edge/ridge positions (S, 2), strengths (S,), signed step polarity (S,), inside (S,)."""
    h, w = img.shape
    off = np.arange(-reach, reach + 1e-9, _STEP)
    pts = base[:, None, :] + off[None, :, None] * normal[None, None, :]
    inside = ((pts[..., 0] >= 0) & (pts[..., 0] <= w - 1)
              & (pts[..., 1] >= 0) & (pts[..., 1] <= h - 1)).all(axis=1)
    m = pts.astype(np.float32)
    prof = cv2.remap(img, m[..., 0], m[..., 1], cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_REPLICATE).astype(float)
    if mode == 'ridge':
        bg = np.minimum(prof[:, :4].mean(axis=1), prof[:, -4:].mean(axis=1))
        wgt = np.clip(prof - bg[:, None], 0.0, None)
        s = wgt.sum(axis=1)
        with np.errstate(invalid='ignore', divide='ignore'):
            pos = (wgt * off).sum(axis=1) / s
        return base + np.nan_to_num(pos)[:, None] * normal, s * _STEP, np.ones(len(s)), inside
    d = prof[:, 1:] - prof[:, :-1]
    mid = 0.5 * (off[:-1] + off[1:])
    k = np.argmax(np.abs(d), axis=1)
    pol = np.sign(d[np.arange(len(k)), k])
    win = int(round(1.5 / _STEP))
    idx = np.clip(k[:, None] + np.arange(-win, win + 1)[None, :], 0, d.shape[1] - 1)
    dd = np.clip(pol[:, None] * np.take_along_axis(d, idx, axis=1), 0.0, None)
    s = dd.sum(axis=1)
    with np.errstate(invalid='ignore', divide='ignore'):
        pos = (dd * mid[idx]).sum(axis=1) / s
    return base + np.nan_to_num(pos)[:, None] * normal, s, pol, inside


def refine_line(gray: np.ndarray, p0, p1, mode: str = 'step', reach: float = 6.0,
                spacing: float = 3.0, iterations: int = 3, min_fraction: float = 0.2,
                span: float | None = None) -> LineEdges | None:
    """
    Refine the predicted line through ``p0``, ``p1`` (px) on ``gray``; None when not found.

    ``reach`` the search half-length along the normal (px), ``spacing`` the
    distance between stations (px); ``span`` None = stations along the whole
    line inside the image, else along the segment ``p0``–``p1`` lengthened
    by ``span`` × its length at each end (a segment among others); None when
    fewer than 6 points or than ``min_fraction`` of the in-image stations
    remain inliers.
    """
    img = np.asarray(gray)
    if img.ndim != 2 or img.size == 0:
        raise ValueError(f'line refinement needs a 2-D grey image, got shape {img.shape}')
    if mode not in ('step', 'ridge'):
        raise ValueError(f"mode must be 'step' or 'ridge', got {mode!r}")
    if not (reach > 0 and spacing > 0):
        raise ValueError(f'reach and spacing must be > 0, got {reach}, {spacing}')
    img = img.astype(np.float32)
    p0, p1 = (np.asarray(p, dtype=float).reshape(2) for p in (p0, p1))
    d = p1 - p0
    L = float(np.linalg.norm(d))
    if not (np.isfinite(d).all() and L > 1e-6):
        raise ValueError(f'the predicted line needs two distinct finite points, got {p0}, {p1}')
    point, direction = p0, d / L
    h, w = img.shape
    if span is not None:
        if not span >= 0:
            raise ValueError(f'span must be >= 0 or None, got {span}')
        seg = (-span * L, (1.0 + span) * L)
    fit = None
    for it in range(int(iterations)):
        lim = _clip_to_image(point, direction, w, h)
        if lim is None:
            return None
        if span is not None:                     # the segment, in the current parameter
            s0 = (p0 - point) @ direction
            lim = (max(lim[0], s0 + seg[0]), min(lim[1], s0 + seg[1]))
        t = np.arange(lim[0] + 1.0, lim[1] - 1.0 + 1e-9, spacing)
        if t.size < 6:
            return None
        normal = np.array([-direction[1], direction[0]])
        r = reach if it == 0 else min(reach, max(1.5, 4.0 * fit.rms + 1.0))
        pts, s, pol, inside = _search(img, point + t[:, None] * direction, normal, r, mode)
        ok = inside & (s > 0)
        if mode == 'step' and ok.any():
            ok &= pol == np.sign(np.sum(pol[ok] * s[ok]))      # the majority's polarity
        if ok.sum() < 6:
            return None
        ok &= s >= 0.33 * float(np.median(s[ok]))
        keep = ok.copy()
        for _ in range(4):
            if keep.sum() < 6:
                return None
            q = pts[keep]
            c = q.mean(axis=0)
            _, _, vt = np.linalg.svd(q - c, full_matrices=False)
            dirn = vt[0] * (1.0 if vt[0] @ direction >= 0 else -1.0)
            res = (pts - c) @ np.array([-dirn[1], dirn[0]])
            sig = 1.4826 * float(np.median(np.abs(res[keep]))) + 0.05
            new = ok & (np.abs(res) <= 3.0 * sig)
            if (new == keep).all():
                break
            keep = new
        point, direction = c, dirn
        along = (pts[keep] - c) @ dirn
        ends = c + np.array([along.min(), along.max()])[:, None] * dirn
        fit = LineEdges(c, dirn, ends, pts[keep], float(np.sqrt(np.mean(res[keep] ** 2))),
                        float(keep.sum() / max(inside.sum(), 1)))
    if fit is None or fit.fraction < min_fraction:
        return None
    return fit
