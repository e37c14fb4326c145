"""
Marks on a sphere (the CC / special spheres of thesis §3.4): centroids with validity.

The marks are brighter than the sphere body (e.g. background 0, body 160,
marks 255).  Inside the sphere's ROI the image is thresholded half-way
between the body and mark levels and the marks are measured with
:func:`~vs_ros.core.vision.dots.detect_dots` (so the local background of a
mark is the body level).  A mark is valid only if its whole weighted support
lies inside the sphere's interior: a mark cut by the limb has a biased
centroid and is reported lost.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .blobs import BlobRegion, extract_region
from .dots import _disk, detect_dots
from .threshold import check_gray

__all__ = ['MarkDetections', 'detect_marks']


@dataclass(frozen=True)
class MarkDetections:
    """
    Marks found on the sphere: ``centroids`` (K, 2) px, ``valid`` (K,), ``quality`` (K,) SNR.

    ``areas`` (K,) thresholded pixel counts; ``reason`` (K,) ``'ok'`` or
    ``'limb'`` (cut by the sphere's outline) or ``'border'``; ``body_level``
    and ``mark_level`` are the levels used.
    """

    centroids: np.ndarray
    valid: np.ndarray
    quality: np.ndarray
    areas: np.ndarray
    reason: tuple
    body_level: float
    mark_level: float

    def __len__(self) -> int:
        """Return the number of marks."""
        return int(self.centroids.shape[0])


def _empty(body=np.nan, mark=np.nan) -> MarkDetections:
    return MarkDetections(np.zeros((0, 2)), np.zeros(0, bool), np.zeros(0), np.zeros(0, int),
                          (), float(body), float(mark))


def detect_marks(image: np.ndarray, body_level: float | None = None,
                 mark_level: float | None = None, region: BlobRegion | None = None,
                 min_area: int = 3, max_area: int | None = None,
                 min_contrast: float = 10.0, rim_px: int = 2) -> MarkDetections:
    """
    Detect marks brighter than the sphere body; return their centroids and validity.

    ``body_level`` defaults to the median of the sphere's interior,
    ``mark_level`` to its 99.9th percentile; marks need ``mark_level −
    body_level ≥ min_contrast``.  ``region`` is the sphere region if already
    extracted (:func:`~vs_ros.core.vision.blobs.extract_region`).
    """
    img = check_gray(image)
    if region is None:
        region = extract_region(img)
    if region is None:
        return _empty()
    x0, y0 = region.origin
    h, w = region.coverage.shape
    roi = img[y0:y0 + h, x0:x0 + w]
    inside = region.interior
    if not inside.any():
        return _empty()
    vals = roi[inside]
    body = float(np.median(vals)) if body_level is None else float(body_level)
    mark = float(np.percentile(vals, 99.9)) if mark_level is None else float(mark_level)
    if not (np.isfinite(body) and np.isfinite(mark)):
        raise ValueError('body_level and mark_level must be finite')
    if mark - body < float(min_contrast):
        return _empty(body, mark)
    # pixels outside the sphere are set to the body level so they never form marks
    work = roi.astype(np.float32)
    work[~inside] = body
    det = detect_dots(work, threshold=0.5 * (body + mark), min_area=min_area,
                      max_area=max_area, rim_px=rim_px)
    if len(det) == 0:
        return _empty(body, mark)
    # a mark is valid if its support (blob dilated by rim + ring) stays in the interior
    safe = cv2.erode(inside.astype(np.uint8), _disk(rim_px + 2)) > 0
    reasons, valid = [], []
    H, W = img.shape
    for (bx, by, bw, bh) in det.bbox:
        ok = bool(safe[by:by + bh, bx:bx + bw].all())
        at_border = (bx + x0 == 0 or by + y0 == 0 or bx + x0 + bw == W or by + y0 + bh == H)
        reasons.append('border' if at_border else ('ok' if ok else 'limb'))
        valid.append(reasons[-1] == 'ok')
    uv = det.centroids + np.array([x0, y0], dtype=float)
    return MarkDetections(uv, np.array(valid, bool), det.snr, det.areas, tuple(reasons),
                          body, mark)
