"""
Sub-pixel detection of bright (or dark) dots: threshold, label, weighted centroids.

Pipeline (one full-frame pass, then small per-blob regions of interest):

1. threshold once (Otsu, :func:`~vs_ros.core.vision.threshold.otsu_threshold`,
   unless a level is given) with ``cv2.compare``;
2. label the blobs by their outer contours (``cv2.findContours``,
   ``RETR_EXTERNAL``): on a 640×480 frame this costs ~0.05 ms where
   ``cv2.connectedComponentsWithStats`` costs ~1 ms; each blob's pixels are
   recovered exactly, in its ROI, as *filled contour ∧ threshold mask*
   (the 8-connected component, holes included);
3. per blob, the support is the component dilated by ``rim_px`` pixels, so
   that the anti-aliased rim below the threshold counts; the background is
   the median of a ring around the support (other blobs excluded); weights
   are ``I − background`` (not clipped, so that noise stays zero-mean) and the
   centroid is the weighted mean of the pixel centres.

Pixel convention: ``u`` = column, ``v`` = row, pixel centres at integer
coordinates.  A blob whose threshold mask reaches the outermost row or
column is flagged ``touches_border`` (it is probably cut, its centroid
biased): callers must treat it as lost.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .threshold import check_gray, intensity_range, otsu_threshold

__all__ = ['DotDetections', 'detect_dots', 'binary_mask', 'blob_contours']

#: blobs beyond this count (largest kept) are ignored, to bound the cost on garbage images
MAX_BLOBS = 256


@dataclass(frozen=True)
class DotDetections:
    """
    Detected blobs, one row per blob (``K`` may be 0).

    ``centroids`` (K, 2) sub-pixel (u, v); ``areas`` (K,) thresholded pixel
    count; ``mass`` (K,) sum of background-subtracted intensities;
    ``touches_border`` (K,) bool; ``bbox`` (K, 4) int ``(u0, v0, width,
    height)`` of the thresholded blob; ``background`` (K,) local level;
    ``contrast`` (K,) peak minus background; ``snr`` (K,) contrast over the
    local noise (robust std of the background ring; ``inf`` when noise-free);
    ``ellipticity`` (K,) overlap of the blob with its moment ellipse, when the
    detector measured it (:mod:`.local_dots`), else None.
    """

    centroids: np.ndarray
    areas: np.ndarray
    touches_border: np.ndarray
    mass: np.ndarray
    bbox: np.ndarray
    background: np.ndarray
    contrast: np.ndarray
    snr: np.ndarray
    threshold: float | None = None
    ellipticity: np.ndarray | None = None

    def __len__(self) -> int:
        """Return the number of blobs."""
        return int(self.centroids.shape[0])

    @property
    def valid(self) -> np.ndarray:
        """Blobs usable as measurements (not cut by the image border)."""
        return ~self.touches_border

    @classmethod
    def empty(cls, threshold: float | None = None) -> 'DotDetections':
        """Return a detection set with no blob."""
        z = np.zeros(0)
        return cls(np.zeros((0, 2)), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=bool),
                   z, np.zeros((0, 4), dtype=np.int64), z, z, z, threshold)

    def subset(self, keep: np.ndarray) -> 'DotDetections':
        """Return the detections selected by a boolean mask or index array."""
        return DotDetections(self.centroids[keep], self.areas[keep], self.touches_border[keep],
                             self.mass[keep], self.bbox[keep], self.background[keep],
                             self.contrast[keep], self.snr[keep], self.threshold,
                             None if self.ellipticity is None else self.ellipticity[keep])


def _oriented(img: np.ndarray, polarity: str) -> np.ndarray:
    """Return an image in which the blobs are bright."""
    if polarity == 'bright':
        return img
    if polarity != 'dark':
        raise ValueError(f"polarity must be 'bright' or 'dark', got {polarity!r}")
    if img.dtype == np.uint8 or img.dtype == np.uint16:
        return cv2.bitwise_not(img)
    return -img


def binary_mask(img: np.ndarray, threshold: float) -> np.ndarray:
    """Return the uint8 mask (255 / 0) of pixels strictly above ``threshold``."""
    if img.dtype == np.uint8 or img.dtype == np.uint16 or img.dtype == np.float32:
        return cv2.compare(img, float(threshold), cv2.CMP_GT)
    return ((img > threshold).astype(np.uint8)) * np.uint8(255)


def blob_contours(mask: np.ndarray):
    """Return the outer contours of the 8-connected blobs of a uint8 mask."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    return contours


_DISK_CACHE: dict[int, np.ndarray] = {}


def _disk(r: int) -> np.ndarray:
    if r not in _DISK_CACHE:
        _DISK_CACHE[r] = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    return _DISK_CACHE[r]


def _median(x: np.ndarray) -> float:
    """Cheap (upper) median of a 1-D array."""
    k = x.size // 2
    return float(np.partition(x, k)[k])


def detect_dots(image: np.ndarray, threshold: float | None = None, min_area: int = 3,
                max_area: int | None = None, polarity: str = 'bright',
                rim_px: int = 2, ring_px: int = 2) -> DotDetections:
    """
    Detect blobs and return their intensity-weighted sub-pixel centroids.

    ``image`` is (H, W) uint8, uint16 or float; ``threshold`` in the image's
    grey levels (after inversion when ``polarity='dark'``), Otsu when None;
    blobs whose thresholded area is outside ``[min_area, max_area]`` are
    dropped.  ``rim_px`` is the dilation that brings the anti-aliased rim
    into the weighted support, ``ring_px`` the width of the background ring.
    An image without contrast (all black, all white) gives no detection.
    """
    img = _oriented(check_gray(image), polarity)
    if int(min_area) < 1:
        raise ValueError(f'min_area must be >= 1, got {min_area}')
    if max_area is not None and int(max_area) < int(min_area):
        raise ValueError(f'max_area ({max_area}) < min_area ({min_area})')
    if int(rim_px) < 0 or int(ring_px) < 1:
        raise ValueError('rim_px must be >= 0 and ring_px >= 1')
    lo, hi = intensity_range(img)
    if hi <= lo:
        return DotDetections.empty(threshold)
    if threshold is None:
        threshold = otsu_threshold(img, value_range=(lo, hi))
        if threshold is None:
            return DotDetections.empty(None)
    elif not np.isfinite(threshold):
        raise ValueError(f'threshold must be finite, got {threshold}')
    mask = binary_mask(img, threshold)
    contours = blob_contours(mask)
    if not contours:
        return DotDetections.empty(threshold)
    rects = np.array([cv2.boundingRect(c) for c in contours], dtype=np.int64).reshape(-1, 4)
    keep = rects[:, 2] * rects[:, 3] >= int(min_area)
    idx = np.flatnonzero(keep)
    if idx.size > MAX_BLOBS:
        order = np.argsort(-(rects[idx, 2] * rects[idx, 3]), kind='stable')
        idx = np.sort(idx[order[:MAX_BLOBS]])
    H, W = img.shape
    pad = int(rim_px) + int(ring_px)
    rim_k = _disk(int(rim_px)) if rim_px > 0 else None
    ring_k = _disk(pad)
    rows = []
    for i in idx:
        x, y, w, h = (int(t) for t in rects[i])
        x0, y0 = max(x - pad, 0), max(y - pad, 0)
        x1, y1 = min(x + w + pad, W), min(y + h + pad, H)
        roi = img[y0:y1, x0:x1]
        on = mask[y0:y1, x0:x1]
        filled = np.zeros(on.shape, np.uint8)
        cv2.drawContours(filled, contours, int(i), 255, -1, offset=(-x0, -y0))
        comp = cv2.bitwise_and(filled, on)
        area = int(cv2.countNonZero(comp))
        if area < min_area or (max_area is not None and area > max_area):
            continue
        others = cv2.bitwise_and(on, cv2.bitwise_not(filled))
        support = cv2.dilate(comp, rim_k) if rim_k is not None else comp
        if cv2.countNonZero(others):
            others_d = cv2.dilate(others, rim_k) if rim_k is not None else others
            support = cv2.bitwise_and(support, cv2.bitwise_not(others_d))
            blocked = cv2.bitwise_or(cv2.dilate(comp, ring_k), others_d)
        else:
            blocked = None
        sel = support > 0
        ring = ~(cv2.dilate(comp, ring_k) > 0) if blocked is None else ~(blocked > 0)
        ring &= ~sel
        vals_ring = roi[ring]
        if vals_ring.size >= 4:
            bg = _median(vals_ring)
            noise = 1.4826 * _median(np.abs(vals_ring - bg))
        else:
            bg, noise = float(lo), 0.0
        vv, uu = np.nonzero(sel)
        wts = roi[vv, uu].astype(float) - bg
        m = float(wts.sum())
        if not m > 0:
            continue
        cu = float(wts @ uu) / m + x0
        cv = float(wts @ vv) / m + y0
        peak = float(wts.max())
        touches = x == 0 or y == 0 or x + w == W or y + h == H
        snr = peak / noise if noise > 0 else np.inf
        rows.append((cu, cv, area, touches, m, x, y, w, h, bg, peak, snr))
    if not rows:
        return DotDetections.empty(threshold)
    a = np.array(rows, dtype=float)
    return DotDetections(centroids=a[:, 0:2].copy(), areas=a[:, 2].astype(np.int64),
                         touches_border=a[:, 3].astype(bool), mass=a[:, 4].copy(),
                         bbox=a[:, 5:9].astype(np.int64), background=a[:, 9].copy(),
                         contrast=a[:, 10].copy(), snr=a[:, 11].copy(),
                         threshold=float(threshold))
