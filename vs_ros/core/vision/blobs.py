"""
Region moments of one blob (a sphere's image): ``(g, n20, n11, n02)`` with validity.

These are the inputs ``μ = (g_x, g_y, n20, n11, n02)`` of thesis (2.56)–(2.59)
(normalised centred moments ``n_ij = μ_ij / m00``; for an ellipse of
semi-axes ``a, b`` and orientation ``β``, ``4 n20 = a² cos²β + b² sin²β``,
thesis B.12).  They are measured in pixels, then converted to metric units
with the camera's :meth:`~vs_ros.core.cameras.base.CameraModel.moments_to_metric`
(thesis 3.8).

Measurement (the largest blob of the thresholded image):

* the *coverage* of each pixel by the region is 1 inside the filled contour
  eroded by one pixel (bright or dark marks on the sphere do not matter),
  and ``(I − background)/(level − background)`` in the anti-aliased rim band
  (``level`` = median of the interior), clipped to ``[−3σ/A, 1 + 3σ/A]``
  (``σ`` the local noise, ``A`` the contrast) so that noise stays nearly
  zero-mean;
* moments are coverage-weighted sums over pixel centres; since an area-sampled
  image is the region blurred by the pixel's box, the second-order sums exceed
  the region's by the pixel's own second moment ``1/12 px²``, which is
  subtracted from ``n20`` and ``n02`` (digest §8.10);
* sub-pixel edge points (rim pixels moved along the coverage gradient by
  ``c − ½``) give an ellipse fit (``cv2.fitEllipse``, one outlier-rejection
  pass); ``visible_fraction = m00 / (π a b)`` of the fitted ellipse.

Refusals (``valid`` False, ``reason`` set): no blob, too small, blob touching the
image border (unless ``truncated='fit'``, which then uses the ellipse fitted
to the visible edge when enough of it is visible), pixels the camera cannot
lift (catadioptric dead zone, outside a fish-eye image circle), or a visible
fraction below ``min_visible_fraction`` (occlusion).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .dots import _disk, _median, _oriented, binary_mask, blob_contours
from .threshold import check_gray, intensity_range, otsu_threshold

__all__ = ['BlobRegion', 'BlobMoments', 'extract_region', 'region_moments',
           'edge_points', 'fit_ellipse', 'measure_blob', 'PIXEL_SECOND_MOMENT']

#: second moment of a unit pixel about its centre (px²), removed from n20 and n02
PIXEL_SECOND_MOMENT = 1.0 / 12.0


@dataclass(frozen=True)
class BlobRegion:
    """
    Coverage map of the largest blob in its ROI and the levels used to build it.

    ``coverage`` (h, w) float, ``origin`` = (u, v) of its top-left pixel,
    ``interior`` (h, w) bool (filled contour eroded by 1 px), ``touches_border``
    (the thresholded blob reaches the outermost image row or column),
    ``level`` / ``background`` / ``noise`` grey levels, ``area_px`` thresholded
    pixel count, ``snr`` contrast over noise.
    """

    coverage: np.ndarray
    origin: tuple
    interior: np.ndarray
    touches_border: bool
    level: float
    background: float
    noise: float
    area_px: int
    snr: float
    threshold: float


@dataclass(frozen=True)
class BlobMoments:
    """
    Moments of a blob in pixels, their metric version, and validity.

    ``gu, gv, n20, n11, n02`` in pixels (NaN when not measured); ``metric`` =
    ``(g_x, g_y, n20, n11, n02)`` in normalised image units (thesis 3.8) when a
    camera was given; ``area`` = m00 in px²; ``method`` is ``'region'`` or
    ``'ellipse_fit'``; ``quality`` = contrast / noise (SNR, ``inf`` noise-free).
    """

    valid: bool
    reason: str
    gu: float = np.nan
    gv: float = np.nan
    n20: float = np.nan
    n11: float = np.nan
    n02: float = np.nan
    area: float = 0.0
    visible_fraction: float = 0.0
    quality: float = 0.0
    touches_border: bool = False
    method: str = 'region'
    fit_rms_px: float = np.nan
    metric: tuple | None = None

    @property
    def moments(self) -> tuple:
        """``(gu, gv, n20, n11, n02)`` in pixels."""
        return self.gu, self.gv, self.n20, self.n11, self.n02


def extract_region(image: np.ndarray, threshold: float | None = None,
                   polarity: str = 'bright', rim_px: int = 2, ring_px: int = 3,
                   min_area: int = 5, hollow: bool = False) -> BlobRegion | None:
    """
    Return the coverage map of the largest blob, or ``None`` when there is none.

    The coverage is that of the blob's filled outer contour, holes included.
    ``hollow``: the blob may be a ring, so its ``level`` is the median of the
    interior's foreground (thresholded) pixels, not of the whole interior,
    whose hole is background.
    """
    img = _oriented(check_gray(image), polarity)
    lo, hi = intensity_range(img)
    if hi <= lo:
        return None
    if threshold is None:
        threshold = otsu_threshold(img, value_range=(lo, hi))
        if threshold is None:
            return None
    elif not np.isfinite(threshold):
        raise ValueError(f'threshold must be finite, got {threshold}')
    mask = binary_mask(img, threshold)
    contours = blob_contours(mask)
    if not contours:
        return None
    areas = [cv2.contourArea(c) + len(c) for c in contours]
    i = int(np.argmax(areas))
    x, y, w, h = cv2.boundingRect(contours[i])
    H, W = img.shape
    pad = int(rim_px) + int(ring_px)
    x0, y0 = max(x - pad, 0), max(y - pad, 0)
    x1, y1 = min(x + w + pad, W), min(y + h + pad, H)
    roi = img[y0:y1, x0:x1].astype(float)
    on = mask[y0:y1, x0:x1]
    filled = np.zeros(on.shape, np.uint8)
    cv2.drawContours(filled, contours, i, 255, -1, offset=(-x0, -y0))
    area_px = int(cv2.countNonZero(cv2.bitwise_and(filled, on)))
    if area_px < int(min_area):
        return None
    others = cv2.bitwise_and(on, cv2.bitwise_not(filled))
    others_d = cv2.dilate(others, _disk(max(int(rim_px), 1)))
    support = cv2.dilate(filled, _disk(int(rim_px))) if rim_px > 0 else filled.copy()
    support = (support > 0) & ~(others_d > 0)
    interior = cv2.erode(filled, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_REPLICATE) > 0
    ring = ~(cv2.dilate(filled, _disk(pad)) > 0) & ~(others_d > 0) & ~support
    # pixels of the ROI outside the image do not exist; the ROI is clipped already
    vals = roi[ring]
    if vals.size >= 8:
        bg = _median(vals)
        noise = 1.4826 * _median(np.abs(vals - bg))
    else:
        bg, noise = float(lo), 0.0
    inside = interior & (on > 0) if hollow else interior
    fallback = (filled > 0) & (on > 0) if hollow else filled > 0
    inner = roi[inside] if inside.any() else roi[fallback]
    level = _median(inner) if inner.size else float(hi)
    contrast = level - bg
    if not contrast > 0:
        return None
    band = support & ~interior
    cov = np.zeros(roi.shape)
    cov[interior] = 1.0
    slack = 3.0 * noise / contrast
    cov[band] = np.clip((roi[band] - bg) / contrast, -slack, 1.0 + slack)
    touches = x == 0 or y == 0 or x + w == W or y + h == H
    snr = contrast / noise if noise > 0 else np.inf
    return BlobRegion(coverage=cov, origin=(x0, y0), interior=interior, touches_border=touches,
                      level=float(level), background=float(bg), noise=float(noise),
                      area_px=area_px, snr=float(snr), threshold=float(threshold))


def region_moments(coverage: np.ndarray, origin=(0, 0),
                   pixel_correction: bool = True) -> tuple[float, ...]:
    """
    Return ``(m00, gu, gv, n20, n11, n02)`` of a coverage map, in pixels.

    ``n_ij = μ_ij / m00`` (thesis 2.56 inputs), minus ``1/12 px²`` on
    ``n20``/``n02`` when ``pixel_correction`` (digest §8.10).
    """
    c = np.asarray(coverage, dtype=float)
    if c.ndim != 2 or c.size == 0:
        raise ValueError('coverage must be a non-empty 2-D array')
    m00 = float(c.sum())
    if not m00 > 0:
        raise ValueError('coverage has no positive mass')
    h, w = c.shape
    u = np.arange(w, dtype=float)
    v = np.arange(h, dtype=float)
    cu = c.sum(axis=0)
    cv = c.sum(axis=1)
    gu = float(cu @ u) / m00
    gv = float(cv @ v) / m00
    du, dv = u - gu, v - gv
    n20 = float(cu @ (du * du)) / m00
    n02 = float(cv @ (dv * dv)) / m00
    n11 = float(dv @ c @ du) / m00
    if pixel_correction:
        n20 -= PIXEL_SECOND_MOMENT
        n02 -= PIXEL_SECOND_MOMENT
    return m00, gu + origin[0], gv + origin[1], n20, n11, n02


def edge_points(region: BlobRegion, image_shape: tuple | None = None,
                lo: float = 0.1, hi: float = 0.9) -> np.ndarray:
    """
    Sub-pixel edge points ``(K, 2)`` (u, v) of a region, from its rim coverage.

    A rim pixel of coverage ``c`` lies ``c − ½`` pixel inside a straight edge;
    it is moved by that amount along the outward normal ``−∇c/‖∇c‖``.  Pixels
    on the outermost image rows / columns are skipped (the border is not an
    edge of the object).
    """
    c = region.coverage.astype(np.float32)
    gx = cv2.Sobel(c, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE)
    gy = cv2.Sobel(c, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE)
    sel = (c > lo) & (c < hi)
    vv, uu = np.nonzero(sel)
    g = np.hypot(gx[vv, uu], gy[vv, uu])
    ok = g > 1e-6
    vv, uu, g = vv[ok], uu[ok], g[ok]
    nu, nv = -gx[vv, uu] / g, -gy[vv, uu] / g
    d = c[vv, uu] - 0.5
    u = uu + region.origin[0] + nu * d
    v = vv + region.origin[1] + nv * d
    if image_shape is not None:
        H, W = image_shape
        au, av = uu + region.origin[0], vv + region.origin[1]
        keep = (au > 0) & (av > 0) & (au < W - 1) & (av < H - 1)
        u, v = u[keep], v[keep]
    return np.stack([u, v], axis=-1).astype(float)


def fit_ellipse(points: np.ndarray, reject: float = 3.0):
    """
    Fit an ellipse to edge points; return ``(moments, axes, angle, rms)`` or ``None``.

    ``moments`` = ``(gu, gv, n20, n11, n02)`` of the filled ellipse (thesis
    B.12), ``axes`` = semi-axes ``(a, b)``, ``angle`` of axis ``a`` (rad),
    ``rms`` = RMS radial residual (px) after one pass rejecting points farther
    than ``reject`` × the median residual (at least 0.5 px).
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if pts.shape[0] < 6:
        return None

    def fit(p):
        (cu, cv), (fw, fh), ang = cv2.fitEllipse(p.astype(np.float32))
        a, b, t = fw / 2.0, fh / 2.0, np.deg2rad(ang)
        if not (np.isfinite([cu, cv, a, b, t]).all() and a > 0 and b > 0):
            return None
        c, s = np.cos(t), np.sin(t)
        du, dv = p[:, 0] - cu, p[:, 1] - cv
        x, y = c * du + s * dv, -s * du + c * dv
        r = np.hypot(x / a, y / b)
        res = (r - 1.0) * np.sqrt(a * b)
        return (cu, cv, a, b, t), res

    out = fit(pts)
    if out is None:
        return None
    _, res = out
    tol = max(reject * float(np.median(np.abs(res))), 0.5)
    keep = np.abs(res) <= tol
    if keep.sum() >= 6 and not keep.all():
        out = fit(pts[keep])
        if out is None:
            return None
    (cu, cv, a, b, t), res = out
    c, s = np.cos(t), np.sin(t)
    mom = (cu, cv, (a * a * c * c + b * b * s * s) / 4.0, (a * a - b * b) * s * c / 4.0,
           (a * a * s * s + b * b * c * c) / 4.0)
    return mom, (a, b), t, float(np.sqrt(np.mean(res ** 2)))


def _dead_zone_hit(region: BlobRegion, camera) -> bool:
    """Return True when some pixel of the filled region cannot be lifted by the camera."""
    if camera is None or not hasattr(camera, 'can_lift'):
        return False
    vv, uu = np.nonzero(region.coverage > 0.5)
    uv = np.stack([uu + region.origin[0], vv + region.origin[1]], axis=-1).astype(float)
    return bool(not np.all(camera.can_lift(uv)))


def measure_blob(image: np.ndarray, camera=None, threshold: float | None = None,
                 polarity: str = 'bright', truncated: str = 'lost', min_area: int = 20,
                 min_visible_fraction: float = 0.9, min_fit_fraction: float = 0.5,
                 min_edge_points: int = 20) -> BlobMoments:
    """
    Measure the moments of the largest blob (a sphere's image) with validity.

    A complete blob (not touching the border, ``visible_fraction ≥
    min_visible_fraction``) is measured from its region.  Otherwise it is
    refused (``'border'`` or ``'occluded'``), unless ``truncated='fit'``: then
    the moments of the ellipse fitted to the visible edge are returned when at
    least ``min_fit_fraction`` of that ellipse is visible.  ``camera``
    (optional) gives the metric moments (thesis 3.8) and the lift-validity
    check (dead zone).
    """
    if truncated not in ('lost', 'fit'):
        raise ValueError(f"truncated must be 'lost' or 'fit', got {truncated!r}")
    img = check_gray(image)
    region = extract_region(img, threshold, polarity, min_area=1)
    if region is None:
        return BlobMoments(False, 'no_blob')
    m00, gu, gv, n20, n11, n02 = region_moments(region.coverage, region.origin)
    base = {'area': m00, 'quality': region.snr, 'touches_border': region.touches_border}
    if region.area_px < int(min_area):
        return BlobMoments(False, 'too_small', gu, gv, n20, n11, n02, **base)
    if _dead_zone_hit(region, camera):
        return BlobMoments(False, 'dead_zone', gu, gv, n20, n11, n02, **base)
    pts = edge_points(region, img.shape)
    fit = fit_ellipse(pts) if pts.shape[0] >= int(min_edge_points) else None
    if fit is not None:
        (fa, fb), rms = fit[1], fit[3]
        visible = float(m00 / (np.pi * fa * fb))
    else:
        visible, rms = (0.0 if region.touches_border else 1.0), np.nan
    mom, method, reason = (gu, gv, n20, n11, n02), 'region', 'ok'
    if region.touches_border or visible < min_visible_fraction:
        if truncated == 'fit' and fit is not None and visible >= min_fit_fraction:
            mom, method = fit[0], 'ellipse_fit'
        else:
            reason = 'border' if region.touches_border else 'occluded'
    metric = None
    if camera is not None and reason == 'ok':
        metric = tuple(float(x) for x in camera.moments_to_metric(*mom))
    return BlobMoments(reason == 'ok', reason, *(float(x) for x in mom), area=m00,
                       visible_fraction=visible, quality=region.snr,
                       touches_border=region.touches_border, method=method,
                       fit_rms_px=rms, metric=metric)
