"""Global grey-level threshold (Otsu) and the image checks shared by the extractors."""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ['check_gray', 'intensity_range', 'otsu_threshold', 'histogram']

#: number of histogram bins used for non-uint8 images
N_BINS = 256


def check_gray(image: np.ndarray) -> np.ndarray:
    """
    Validate a single-channel image (uint8, uint16 or float) and return it as an array.

    Raises ``ValueError`` for a wrong rank, a zero size, an unsupported dtype
    or non-finite float values.
    """
    img = np.asarray(image)
    if img.ndim != 2:
        raise ValueError(f'expected a 2-D (H, W) grey image, got shape {img.shape}')
    if img.size == 0:
        raise ValueError(f'image has zero size {img.shape}')
    if img.dtype == np.uint8 or img.dtype == np.uint16:
        return img
    if np.issubdtype(img.dtype, np.floating):
        if not np.isfinite(img).all():
            raise ValueError('float image contains NaN or inf')
        return img
    raise ValueError(f'unsupported image dtype {img.dtype} (uint8, uint16 or float)')


def intensity_range(image: np.ndarray) -> tuple[float, float]:
    """Return ``(min, max)`` of the image (OpenCV for speed when possible)."""
    if image.dtype in (np.uint8, np.uint16, np.float32, np.float64):
        lo, hi, _, _ = cv2.minMaxLoc(image)
        return float(lo), float(hi)
    return float(image.min()), float(image.max())


def histogram(image: np.ndarray, lo: float, hi: float, row_step: int = 2):
    """
    Return ``(counts, edges)`` of a 256-bin histogram of every ``row_step``-th row and column.

    uint8 images use one bin per grey level; other types 256 equal bins over
    ``[lo, hi]``.  Taking every other row and column quarters the cost (OpenCV
    bins about 2 ns a pixel here: 0.65 ms for a whole VGA frame) and does not
    change where the two modes of a blob image lie.
    """
    step = max(int(row_step), 1)
    sub = image[::step, ::step]
    if image.dtype == np.uint8:
        counts = cv2.calcHist([sub], [0], None, [256], [0, 256]).ravel()
        return counts, np.arange(257, dtype=float) - 0.5
    if sub.dtype not in (np.uint16, np.float32):
        sub = sub.astype(np.float32)
    span = max(hi - lo, 1e-12)
    edges = lo + span * np.arange(N_BINS + 1) / N_BINS
    edges[-1] = hi + span * 1e-6
    counts = cv2.calcHist([np.ascontiguousarray(sub)], [0], None, [N_BINS],
                          [float(edges[0]), float(edges[-1])]).ravel()
    return counts, edges


def otsu_threshold(image: np.ndarray, row_step: int = 2,
                   value_range: tuple[float, float] | None = None) -> float | None:
    """
    Otsu's split of the grey levels, placed at the mid-point of the two class means.

    Otsu's criterion (maximal between-class variance) is nearly flat between
    the background and the blob levels of a sparse blob image, so its argmax
    can sit anywhere in that plateau (e.g. just above the noise).  The split
    it finds is kept, and the threshold is moved to the mid-point of the two
    class means (one Ridler–Calvard step), a stable half-contrast level.
    ``value_range`` = known ``(min, max)`` of the image (skips a pass).
    Returns ``None`` for an image without contrast.
    """
    img = check_gray(image)
    lo, hi = intensity_range(img) if value_range is None else value_range
    if hi <= lo:
        return None
    counts, edges = histogram(img, lo, hi, row_step)
    centres = 0.5 * (edges[:-1] + edges[1:])
    total = counts.sum()
    if total <= 0:
        return None
    p = counts / total
    w0 = np.cumsum(p)
    m0 = np.cumsum(p * centres)
    mt = m0[-1]
    w1 = 1.0 - w0
    valid = (w0 > 0) & (w1 > 1e-12)
    if not valid.any():
        return None
    between = np.zeros_like(w0)
    between[valid] = (mt * w0[valid] - m0[valid]) ** 2 / (w0[valid] * w1[valid])
    k = int(np.argmax(between))
    mu0 = m0[k] / w0[k]
    mu1 = (mt - m0[k]) / w1[k]
    return float(0.5 * (mu0 + mu1))
