"""
Every line of an image: connected components, each fitted with a great circle on the sphere.

The image of a 3D line is the great circle ``n1 · p_s = 0`` of its
interpretation plane (thesis 2.32), whatever the central camera.  The
thresholded image is split into 8-connected components; each component,
dilated by one pixel so that its anti-aliased rim counts, is lifted to the
sphere and ``n1`` is the eigenvector of the smallest eigenvalue of the
weighted scatter ``M = Σ w p_s p_sᵀ`` (``w`` = grey level above the
background): a total-least-squares great-circle fit, as in
:func:`vs_ros.core.vision.lines.fit_line` but per component.  A drawn line
(a tube) images as a band symmetric about that great circle, so the fit is
unbiased.

Each fit also gives the visible arc: its centre ray ``c`` (the eigenvector of
the largest eigenvalue) and the angles ``ψ`` of its ends about ``n1``, and
``width_ratio = √(λ_min/λ_mid)``, the band's RMS width over its RMS length:
two merged lines, a corner or a blob are thick (large ratio), a line is thin.
``n1`` is returned with an arbitrary sign; orienting it is the tracker's job.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .dots import binary_mask
from .threshold import check_gray, otsu_threshold
from ..geometry.vectors import cross

__all__ = ['LineBlob', 'detect_line_blobs', 'arc_point']

#: components beyond this count (largest kept) are ignored, to bound the cost on garbage images
MAX_COMPONENTS = 64


@dataclass(frozen=True)
class LineBlob:
    """
    One component's great-circle fit.

    ``n1`` (3,) unit normal (sign arbitrary); ``centre`` (3,) unit ray at the
    middle of the visible arc; ``n_pixels`` thresholded pixel count;
    ``width_ratio`` RMS width / RMS length; ``rays`` (K, 3) the lifted rays
    of the thresholded pixels (for the arc's ends once ``n1`` is oriented).
    """

    n1: np.ndarray
    centre: np.ndarray
    width_ratio: float
    n_pixels: int
    rays: np.ndarray

    def arc(self, n1: np.ndarray) -> tuple[float, float]:
        """``(ψ_min, ψ_max)`` of the visible arc about ``n1`` (±``self.n1``) from the centre."""
        t = cross(n1, self.centre)
        psi = np.arctan2(self.rays @ t, self.rays @ self.centre)
        return float(psi.min()), float(psi.max())


def arc_point(n1: np.ndarray, centre: np.ndarray, psi) -> np.ndarray:
    """Ray(s) of the great circle ``n1`` at angle(s) ``ψ`` from ``centre`` about ``n1``."""
    t = cross(n1, centre)
    psi = np.asarray(psi, dtype=float)[..., None]
    return np.cos(psi) * centre + np.sin(psi) * t


def _background(img: np.ndarray, mask: np.ndarray) -> float:
    below = img[::4][~mask[::4]]
    return float(np.median(below)) if below.size else 0.0


def detect_line_blobs(image: np.ndarray, camera, threshold: float | None = None,
                      min_area: int = 30) -> list[LineBlob]:
    """
    Fit every bright component of at least ``min_area`` pixels (see the module docstring).

    ``threshold`` None = Otsu.  Pixels the camera cannot lift (dead zone, out
    of a fish-eye circle) are ignored; a component left with fewer than
    ``min_area`` liftable pixels is dropped.
    """
    img = check_gray(image)
    if int(min_area) < 1:
        raise ValueError(f'min_area must be >= 1, got {min_area}')
    thr = otsu_threshold(img) if threshold is None else float(threshold)
    if thr is None:
        return []
    mask = binary_mask(img, thr) > 0
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n <= 1:
        return []
    bg = _background(img, mask)
    order = 1 + np.argsort(-stats[1:, cv2.CC_STAT_AREA])[:MAX_COMPONENTS]
    H, W = img.shape
    kernel = np.ones((3, 3), np.uint8)
    can = getattr(camera, 'can_lift', None)
    out = []
    for k in order:
        if stats[k, cv2.CC_STAT_AREA] < min_area:
            break
        x, y, w, h = (int(v) for v in stats[k, :4])
        u0, v0 = max(x - 1, 0), max(y - 1, 0)
        u1, v1 = min(x + w + 1, W), min(y + h + 1, H)
        lab = labels[v0:v1, u0:u1]
        own = (lab == k).astype(np.uint8)
        support = (cv2.dilate(own, kernel) > 0) & ((lab == 0) | (lab == k))
        vv, uu = np.nonzero(support)
        uv = np.stack([uu + u0, vv + v0], axis=-1).astype(float)
        wts = np.clip(img[v0:v1, u0:u1][vv, uu].astype(float) - bg, 0.0, None)
        core = own[vv, uu] > 0
        ok = np.ones(len(uv), bool) if can is None else np.asarray(can(uv), bool)
        if np.count_nonzero(ok & core) < min_area:
            continue
        uv, wts, core = uv[ok], wts[ok], core[ok]
        p = camera.lift(uv)
        M = (p * wts[:, None]).T @ p
        evals, evecs = np.linalg.eigh(M)
        if not evals[1] > 0:
            continue
        n1, c = evecs[:, 0], evecs[:, 2]
        if c @ p[core].sum(axis=0) < 0:
            c = -c
        ratio = float(np.sqrt(max(evals[0], 0.0) / evals[1]))
        out.append(LineBlob(n1, c, ratio, int(np.count_nonzero(core)), p[core]))
    return out
