"""
Fit of the image of a 3D line: interpretation-plane normal n1, for any central camera.

The image of a line is the great circle ``n1 · p_s = 0`` on the sphere
(thesis 2.32); on a perspective image it is a straight line, on a
catadioptric one the conic (2.29).  Instead of fitting each image curve
separately, the pixels of the (largest) bright line blob are lifted to the
sphere and ``n1`` is the eigenvector of the smallest eigenvalue of the
intensity-weighted scatter ``Σ w p_s p_sᵀ`` — a total-least-squares
great-circle fit, exact for every camera model.  The conic coefficients of
(2.29) follow from ``n1``; for a perspective camera the image line is
``n1x x + n1y y + n1z = 0`` (thesis 2.25).  The sign of ``n1`` is fixed by
``n1z ≥ 0`` (digest §6.7).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .blobs import extract_region
from .threshold import check_gray

__all__ = ['LineFit', 'fit_line', 'line_conic']


@dataclass(frozen=True)
class LineFit:
    """Interpretation-plane normal ``n1`` (3,), validity, RMS residual (rad), pixel count."""

    valid: bool
    reason: str
    n1: np.ndarray
    rms_rad: float = np.nan
    n_pixels: int = 0
    quality: float = 0.0


def line_conic(n1: np.ndarray, xi: float) -> np.ndarray:
    """Coefficients ``(e0 … e5)`` of the catadioptric line image, thesis (2.29)."""
    nx, ny, nz = np.asarray(n1, dtype=float)
    x2 = xi * xi - 1.0
    return np.array([nz * nz * xi * xi + x2 * nx * nx, nz * nz * xi * xi + x2 * ny * ny,
                     x2 * nx * ny, -nx * nz, -ny * nz, -nz * nz])


def fit_line(image: np.ndarray, camera, threshold: float | None = None,
             polarity: str = 'bright', min_pixels: int = 20,
             max_rms_rad: float = 0.01) -> LineFit:
    """
    Fit ``n1`` to the largest line blob of an image (see the module docstring).

    Lost (``valid`` False) when there is no blob, fewer than ``min_pixels``
    pixels, or a residual RMS above ``max_rms_rad`` (not a single line).
    """
    img = check_gray(image)
    nan = np.full(3, np.nan)
    region = extract_region(img, threshold, polarity, min_area=1)
    if region is None:
        return LineFit(False, 'no_blob', nan)
    c = np.clip(region.coverage, 0.0, None)
    vv, uu = np.nonzero(c > 0)
    if vv.size < int(min_pixels):
        return LineFit(False, 'too_small', nan, n_pixels=int(vv.size))
    uv = np.stack([uu + region.origin[0], vv + region.origin[1]], axis=-1).astype(float)
    if hasattr(camera, 'can_lift'):
        ok = camera.can_lift(uv)
        uv, vv, uu = uv[ok], vv[ok], uu[ok]
    if uv.shape[0] < int(min_pixels):
        return LineFit(False, 'too_small', nan, n_pixels=int(uv.shape[0]))
    p = camera.lift(uv)
    w = c[vv, uu]
    M = (p * w[:, None]).T @ p
    evals, evecs = np.linalg.eigh(M)
    n1 = evecs[:, 0]
    if n1[2] < 0:
        n1 = -n1
    rms = float(np.sqrt(max(evals[0], 0.0) / w.sum()))
    if rms > max_rms_rad:
        return LineFit(False, 'not_a_line', n1, rms, int(uv.shape[0]), region.snr)
    return LineFit(True, 'ok', n1, rms, int(uv.shape[0]), region.snr)
