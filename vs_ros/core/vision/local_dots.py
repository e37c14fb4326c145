"""
Dots found by their *local* contrast, each measured between its own dark and bright levels.

Real frames have no single grey level that separates the dots from the rest
(posters, a bright wall, a shadow across the target), so the detection runs
in two steps, after ViSP's ``vpDot2`` (Marchand et al., "ViSP for visual
servoing", IEEE RAM 2005: a dot is the connected set of pixels inside a
grey-level interval set from the dot's own levels):

1. **candidates**: pixels brighter than their neighbourhood's mean by at
   least ``min_contrast`` (``cv2.adaptiveThreshold``, box mean over
   ``block_px``, ~1/8 of the image by default, so a dot up to ~half the block
   across is found whole; and again over a third of it, so that a dot inside
   a bright band, e.g. a shadow on a bright backing seen inverted, is not
   merged with the band); their outer contours are screened cheaply (size,
   bounding-box aspect, compactness ``4πA/P²`` of the outline);
2. **per dot**: in a small window around the candidate, the local dark level
   ``b`` (median of a ring around it) and bright level ``p`` (its brightest
   pixels) give the dot's own threshold ``b + ½ (p − b)``; the dot is the
   connected component of that window above it that contains the candidate's
   peak.  Its sub-pixel centre is the intensity-weighted centroid
   ``Σ w x / Σ w`` with ``w = min((I − b) / (l − b), 1)``, ``l`` the dot's own
   level (median of its pixels above the threshold), over the component
   dilated by ``rim_px``: the rim's pixels weigh their share of the edge
   (anti-aliasing, blur), the inside weighs 1 whatever the shading across the
   dot (a pure ``I − b`` weight leans towards the lit side: 1.5 px under a
   shadow edge on a 12 px dot, 1.25 px with this weight); other bright
   structures in the window are masked.

Shape: ``ellipticity`` is the overlap (intersection over union) of the
component with the ellipse of the same second moments (1 for an ellipse,
~0.85 for a square, lower for strokes and letters); blobs below
``min_ellipticity`` are dropped.  ``polarity='dark'`` finds dark dots on a
bright background (the image is inverted first).  The result is a
:class:`~vs_ros.core.vision.dots.DotDetections`, whose ``contrast`` is
``p − b`` and ``background`` is ``b`` (in the inverted image for dark dots),
with the extra ``ellipticity`` column.
"""

from __future__ import annotations

import cv2
import numpy as np

from .dots import _disk, _median, _oriented, DotDetections
from .threshold import check_gray

__all__ = ['detect_local_dots', 'default_block']

#: candidates kept after the cheap contour screen (the largest first: noise specks are
#: small), to bound the cost on garbage images
MAX_CANDIDATES = 400

#: outlines less compact than this (4πA/P², 1 for a disc) are not refined (cheap screen;
#: the refined blob's ellipticity is the real test)
MIN_CIRCULARITY = 0.3


def default_block(shape) -> int:
    """Odd neighbourhood size of the candidate threshold: ~1/8 of the larger image side."""
    b = max(int(max(shape[:2]) // 8), 15)
    return b | 1


def _as_uint8(img: np.ndarray):
    """Return ``(uint8 image, scale)``: grey levels of other types mapped to 0..255."""
    if img.dtype == np.uint8:
        return img, 1.0
    lo, hi = float(img.min()), float(img.max())
    if hi <= lo:
        return np.zeros(img.shape, np.uint8), 1.0
    s = 255.0 / (hi - lo)
    return np.clip((img.astype(np.float32) - lo) * s, 0, 255).astype(np.uint8), s


def _moment_ellipse_iou(comp: np.ndarray) -> float:
    """
    Return the IoU of a binary component with the ellipse of its second moments.

    The ellipse is ``(x − g)ᵀ Σ⁻¹ (x − g) ≤ 4`` (a filled ellipse of semi-axes
    ``a, b`` has variances ``a²/4, b²/4``, thesis B.12), ``Σ`` the pixels'
    covariance plus the ``1/12 px²`` of each pixel's own extent; it is
    evaluated at the pixel centres.
    """
    m = cv2.moments(comp, binaryImage=True)
    n = m['m00']
    if n < 3:
        return 0.0
    gu, gv = m['m10'] / n, m['m01'] / n
    s20 = m['mu20'] / n + 1.0 / 12
    s02 = m['mu02'] / n + 1.0 / 12
    s11 = m['mu11'] / n
    det = s20 * s02 - s11 * s11
    if not det > 0:
        return 0.0
    h, w = comp.shape
    X = np.arange(w, dtype=np.float32)[None, :] - np.float32(gu)
    Y = np.arange(h, dtype=np.float32)[:, None] - np.float32(gv)
    d2 = (np.float32(s02 / det) * X * X - np.float32(2 * s11 / det) * X * Y
          + np.float32(s20 / det) * Y * Y)
    ell = d2 <= 4.0
    on = comp > 0
    inter = int(np.count_nonzero(ell & on))
    return inter / (int(np.count_nonzero(ell)) + int(n) - inter)


def detect_local_dots(image: np.ndarray, polarity: str = 'bright', block_px: int | None = None,
                      min_contrast: float = 20.0, min_area: int = 6,
                      max_area: int | None = None, min_ellipticity: float = 0.6,
                      rim_px: int = 1, roi=None, near=None,
                      near_px: float = 0.0) -> DotDetections:
    """
    Detect dots by local contrast; return their weighted sub-pixel centroids (module doc).

    ``min_contrast`` in grey levels of a 0..255 scale (other dtypes are
    mapped to it); ``block_px`` the candidate neighbourhood (odd, default
    :func:`default_block`); ``roi`` = ``(u0, v0, u1, v1)`` restricts the
    search (a hint; blobs outside are ignored); ``near`` (M, 2) with
    ``near_px``: only candidates within ``near_px`` of one of these points are
    looked at (a tracker's predictions: the cost is then that of the tracked
    dots, not of the clutter; a candidate cut by that disc is measured whole,
    from the image).  Border-touching blobs are kept, flagged
    ``touches_border``.
    """
    img = _oriented(check_gray(image), polarity)
    if int(min_area) < 1:
        raise ValueError(f'min_area must be >= 1, got {min_area}')
    if max_area is not None and int(max_area) < int(min_area):
        raise ValueError(f'max_area ({max_area}) < min_area ({min_area})')
    if not (np.isfinite(min_contrast) and min_contrast > 0):
        raise ValueError(f'min_contrast must be > 0, got {min_contrast}')
    if not 0 <= min_ellipticity < 1:
        raise ValueError(f'min_ellipticity must be in [0, 1), got {min_ellipticity}')
    g, scale = _as_uint8(img)
    H, W = g.shape
    block = int(block_px) if block_px else default_block(g.shape)
    block = max(block | 1, 3)
    ox = oy = 0
    if roi is not None:
        u0, v0, u1, v1 = (int(round(float(t))) for t in roi)
        u0, v0, u1, v1 = max(u0, 0), max(v0, 0), min(u1, W), min(v1, H)
        if u1 - u0 < 3 or v1 - v0 < 3:
            return DotDetections.empty(None)
        g, ox, oy = g[v0:v1, u0:u1], u0, v0
    cap = max_area if max_area is not None else (block * block) // 4
    screened = []
    masks = []
    keep = None
    if near is not None:
        # only the neighbourhoods of the given points are looked at
        pts = np.asarray(near, dtype=float).reshape(-1, 2)
        pts = pts[np.isfinite(pts).all(axis=1)] - (ox, oy)
        keep = np.zeros(g.shape, np.uint8)
        for u, v in pts:
            cv2.circle(keep, (int(round(u)), int(round(v))), int(np.ceil(near_px)) + 2, 255, -1)
    for b in (block, max(block // 3, 3) | 1):
        mask = cv2.adaptiveThreshold(g, 255, cv2.ADAPTIVE_THRESH_MEAN_C, cv2.THRESH_BINARY,
                                     b, -float(min_contrast))
        masks.append(mask)
        if keep is not None:
            mask = cv2.bitwise_and(mask, keep)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        for c in contours:
            x, y, w, h = cv2.boundingRect(c)
            if w * h < min_area or w > 4 * h + 2 or h > 4 * w + 2 or w * h > 4 * cap:
                continue
            if len(c) > 8:
                # a stroke or a letter: its outline is long for its area (4πA/P² ≪ 1)
                a, p = cv2.contourArea(c), cv2.arcLength(c, True)
                if 4 * np.pi * a < MIN_CIRCULARITY * p * p:
                    continue
            screened.append((w * h, x, y, w, h, len(masks) - 1))
    if not screened:
        return DotDetections.empty(None)
    Hg, Wg = g.shape
    rows = []
    for _, x, y, w, h, which in screened:
        mask = masks[which]
        pad = max(3, (max(w, h) + 1) // 2)
        x0, y0 = max(x - pad, 0), max(y - pad, 0)
        x1, y1 = min(x + w + pad, Wg), min(y + h + pad, Hg)
        roi_img = g[y0:y1, x0:x1]
        cand = mask[y0:y1, x0:x1]
        inner = roi_img[y - y0:y - y0 + h, x - x0:x - x0 + w]
        peak = float(inner.max())
        ring = cv2.dilate(cand, _disk(2)) == 0
        ring_vals = roi_img[ring]
        if ring_vals.size < 8:
            continue
        bg = _median(ring_vals)
        contrast = peak - bg
        if contrast < min_contrast:
            continue
        level = bg + 0.5 * contrast
        on = cv2.compare(roi_img, level, cv2.CMP_GT)
        _, py, _, pxy = cv2.minMaxLoc(inner)
        seed = (pxy[0] + x - x0, pxy[1] + y - y0)
        n, lab = cv2.connectedComponents(on, connectivity=8)
        k = lab[seed[1], seed[0]]
        if k == 0:
            continue
        comp = (lab == k).astype(np.uint8) * 255
        area = int(cv2.countNonZero(comp))
        if area < min_area or (max_area is not None and area > max_area):
            continue
        cx, cy, cw, ch = cv2.boundingRect(comp)
        if cx == 0 and x0 > 0 or cy == 0 and y0 > 0 or (cx + cw == x1 - x0 and x1 < Wg) \
                or (cy + ch == y1 - y0 and y1 < Hg):
            continue            # the component runs out of its window: not a compact dot
        ell = _moment_ellipse_iou(comp)
        if ell < min_ellipticity:
            continue
        others = cv2.bitwise_and(on, cv2.bitwise_not(comp))
        support = cv2.dilate(comp, _disk(int(rim_px))) if rim_px > 0 else comp
        if cv2.countNonZero(others):
            support = cv2.bitwise_and(support, cv2.bitwise_not(cv2.dilate(others, _disk(1))))
        vv, uu = np.nonzero(support)
        # weights: the pixel's share of the dot's own contrast, 1 inside the dot (its
        # level = the median of its pixels above the threshold), fractional on the rim
        lvl = _median(roi_img[comp > 0].astype(float)) - bg
        wts = np.minimum((roi_img[vv, uu].astype(float) - bg) / max(lvl, 1e-9), 1.0)
        m = float(wts.sum())
        if not m > 0:
            continue
        cu = float(wts @ uu) / m + x0 + ox
        cv = float(wts @ vv) / m + y0 + oy
        ax, ay = cx + x0 + ox, cy + y0 + oy
        touches = ax == 0 or ay == 0 or ax + cw == W or ay + ch == H
        noise = 1.4826 * _median(np.abs(ring_vals.astype(float) - bg))
        snr = contrast / noise if noise > 0 else np.inf
        rows.append((cu, cv, area, touches, m / scale, ax, ay, cw, ch, bg / scale,
                     contrast / scale, snr, ell))
    if not rows:
        return DotDetections.empty(None)
    a = np.array(rows, dtype=float)
    # one blob is reached from both scales' candidates: keep the first of blobs < 1 px apart
    d = np.hypot(a[:, 0][:, None] - a[:, 0][None], a[:, 1][:, None] - a[:, 1][None])
    dup = np.triu(d < 1.0, 1).any(axis=0)
    a = a[~dup]
    return DotDetections(centroids=a[:, 0:2].copy(), areas=a[:, 2].astype(np.int64),
                         touches_border=a[:, 3].astype(bool), mass=a[:, 4].copy(),
                         bbox=a[:, 5:9].astype(np.int64), background=a[:, 9].copy(),
                         contrast=a[:, 10].copy(), snr=a[:, 11].copy(), threshold=None,
                         ellipticity=a[:, 12].copy())
