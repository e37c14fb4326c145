"""
Stage 1 for 3D circles: image → the moments of the disc the circle bounds.

:class:`CircleExtractionStage` takes the largest blob (a filled disc, or a
ring, which is filled: :func:`vision.blobs.extract_region` with ``hollow``),
with the anti-aliasing coverage of its outer rim, and measures

* its normalised centred image moments ``(g_u, g_v, n20, n11, n02)`` in
  pixels (with the ``1/12 px²`` pixel correction), the inputs of the
  perspective ellipse features (thesis 2.110) once converted by
  :meth:`~vs_ros.core.cameras.base.CameraModel.moments_to_metric` (3.8);
* its spherical moments ``m_ijk`` up to order 4 (thesis 2.61, with the
  camera's area weight 2.63/2.64/D.7: :mod:`vision.spherical_moments`),
  which make the spherical families (2.113, 2.114) camera-agnostic; order 4
  because the order-2 matrices need them (2.71).

A region that is absent, too small, cut by the image border, reaching
pixels the camera cannot lift (dead zone, outside the field of view) or
occluded (``m00`` below ``min_visible_fraction`` of its fitted ellipse) is
reported lost: every entry NaN with quality 0 — unless ``truncated='edges'``:
then the disc's outer rim is refined from sub-pixel grey-level edge points
along the predicted ellipse (the last frame's, else the blob's fit;
:func:`vision.ellipse_edges.refine_ellipse`, the border's and the occluder's
points rejected) and a disc whose rim is cut is measured from that ellipse:
its pixel moments (thesis B.12) and the spherical moments of its
supersampled coverage, quality the seen share of the rim.  A ring must be a few pixels
wide in the image (≳ 3 px) for its rim to be found.
"""

from __future__ import annotations

import cv2
import numpy as np

from ...features.moments import moment_exponents
from ...vision.blobs import edge_points, extract_region, fit_ellipse, region_moments
from ...vision.ellipse_edges import refine_ellipse
from ...vision.measurement import Measurement
from ...vision.spherical_moments import spherical_moments

#: the disc's image moments in pixels
CIRCLE_LABELS = ('circle.gu', 'circle.gv', 'circle.n20', 'circle.n11', 'circle.n02')
#: order of the spherical moments measured
MOMENT_ORDER = 4
MOMENT_EXPONENTS = tuple(moment_exponents(MOMENT_ORDER))
#: the disc's spherical moments ``m_ijk`` (``sm.ijk``)
MOMENT_LABELS = tuple(f'sm.{i}{j}{k}' for (i, j, k) in MOMENT_EXPONENTS)
REGION_LABELS = CIRCLE_LABELS + MOMENT_LABELS


def lost_region() -> Measurement:
    """Return the all-lost measurement of the circle extractor."""
    n = len(REGION_LABELS)
    return Measurement(REGION_LABELS, np.full(n, np.nan), np.zeros(n))


def moments_from_measurement(meas: Measurement) -> dict:
    """Return the spherical moments ``{(i, j, k): m_ijk}`` of a circle measurement."""
    vals = meas.get(MOMENT_LABELS)
    return {e: float(v) for e, v in zip(MOMENT_EXPONENTS, vals)}


class CircleExtractionStage:
    """Image and spherical moments of the (filled) circle's image; see the module docstring."""

    def __init__(self, camera, threshold: float | None = None, min_area: int = 20,
                 min_visible_fraction: float = 0.9, truncated: str = 'lost'):
        if not 0.0 < float(min_visible_fraction) <= 1.0:
            raise ValueError(f'min_visible_fraction must be in (0, 1], got '
                             f'{min_visible_fraction}')
        self.camera = camera
        self.min_visible_fraction = float(min_visible_fraction)
        self._ellipse = None
        self.configure(threshold, min_area, truncated)
        #: why the last frame was lost ('ok' when it was not)
        self.reason = 'ok'

    def configure(self, threshold=None, min_area=20, truncated='lost') -> None:
        """Change the threshold (None/negative = automatic), minimum area (px), cut discs."""
        self.threshold = None if threshold is None or threshold < 0 else float(threshold)
        if int(min_area) < 1:
            raise ValueError(f'min_area must be >= 1, got {min_area}')
        if truncated not in ('lost', 'edges'):
            raise ValueError(f"truncated must be 'lost' or 'edges', got {truncated!r}")
        self.min_area = int(min_area)
        self.truncated = truncated

    def reset(self) -> None:
        """Forget the last ellipse (the ``edges`` policy's prediction)."""
        self._ellipse = None

    def _lost(self, reason: str) -> Measurement:
        self.reason = reason
        return lost_region()

    def _unliftable(self, region) -> bool:
        """Return True when the region or its rim band covers a pixel the camera cannot lift."""
        can = getattr(self.camera, 'can_lift', None)
        if can is None:
            return False
        near = cv2.dilate((region.coverage != 0).astype(np.uint8), np.ones((3, 3), np.uint8))
        vv, uu = np.nonzero(near)
        uv = np.stack([uu + region.origin[0], vv + region.origin[1]], axis=-1).astype(float)
        return bool(not np.all(can(uv)))

    def _problem(self, region) -> str | None:
        """Why a region cannot be measured (``no_blob`` … ``dead_zone``), or None."""
        if region is None:
            return 'no_blob'
        if region.area_px < self.min_area:
            return 'too_small'
        if region.touches_border:
            return 'border'
        if self._unliftable(region):
            return 'dead_zone'
        return None

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame → the disc's pixel moments and spherical moments (lost: NaN, quality 0)."""
        region = extract_region(gray, self.threshold, hollow=True, min_area=1)
        if self.truncated == 'edges' and region is not None and region.area_px >= self.min_area:
            cut = self._from_edges(gray, region)
            if cut is not None:
                return cut
        problem = self._problem(region)
        if problem is not None:
            return self._lost(problem)
        m00, gu, gv, n20, n11, n02 = region_moments(region.coverage, region.origin)
        fit = fit_ellipse(edge_points(region, gray.shape))
        if fit is None:
            return self._lost('no_edge')
        visible = float(m00 / (np.pi * fit[1][0] * fit[1][1]))
        if visible < self.min_visible_fraction:
            return self._lost('occluded')
        m = spherical_moments(region.coverage, region.origin, self.camera, MOMENT_ORDER)
        values = np.concatenate([[gu, gv, n20, n11, n02], [m[e] for e in MOMENT_EXPONENTS]])
        if not np.isfinite(values).all():
            return self._lost('not_finite')
        self.reason = 'ok'
        if self.truncated == 'edges':
            self._ellipse = _ellipse_of((gu, gv, n20, n11, n02))
        return Measurement(REGION_LABELS, values, np.full(values.size, min(visible, 1.0)))

    def _from_edges(self, gray: np.ndarray, region) -> Measurement | None:
        """
        Measure a disc whose rim is cut from its refined ellipse; None = measure the region.

        None when the whole rim is seen (coverage >= 97 %: the region is
        exact) or when no ellipse is found (the region's tests then decide).
        """
        fit = None
        if self._ellipse is not None:
            fit = refine_ellipse(gray, *self._ellipse, min_coverage=0.5)
        if fit is None:
            rim = fit_ellipse(edge_points(region, gray.shape))
            if rim is not None:
                fit = refine_ellipse(gray, rim[0][:2], rim[1], rim[2], min_coverage=0.5)
        if fit is None:
            self._ellipse = None
            return None
        self._ellipse = (fit.centre, fit.axes, fit.angle)
        if fit.coverage >= 0.97 and not region.touches_border:
            return None
        cov, origin = _ellipse_coverage(fit.centre, fit.axes, fit.angle)
        try:
            m = spherical_moments(cov, origin, self.camera, MOMENT_ORDER)
        except ValueError:
            return self._lost('dead_zone')
        values = np.concatenate([fit.moments, [m[e] for e in MOMENT_EXPONENTS]])
        if not np.isfinite(values).all():
            return self._lost('not_finite')
        self.reason = 'edges'
        return Measurement(REGION_LABELS, values, np.full(values.size, fit.coverage))


def _ellipse_of(mom):
    """``(centre, (a, b), angle)`` of the filled ellipse of ``(gu, gv, n20, n11, n02)``."""
    w, vec = np.linalg.eigh(4.0 * np.array([[mom[2], mom[3]], [mom[3], mom[4]]]))
    if not (np.isfinite(w).all() and w[0] > 0):
        return None
    return (np.array(mom[:2], dtype=float), (float(np.sqrt(w[1])), float(np.sqrt(w[0]))),
            float(np.arctan2(vec[1, 1], vec[0, 1])))


def _ellipse_coverage(centre, axes, angle, ss: int = 4):
    """Return the coverage map of a filled ellipse (``ss``² samples a pixel) and its origin."""
    a, b = axes
    r = int(np.ceil(max(a, b))) + 2
    u0, v0 = int(np.floor(centre[0])) - r, int(np.floor(centre[1])) - r
    o = (np.arange(ss) + 0.5) / ss - 0.5
    us = (u0 + np.arange(2 * r + 1)[:, None] + o).ravel()
    vs = (v0 + np.arange(2 * r + 1)[:, None] + o).ravel()
    U, V = np.meshgrid(us, vs)
    c, s = np.cos(angle), np.sin(angle)
    x, y = c * (U - centre[0]) + s * (V - centre[1]), -s * (U - centre[0]) + c * (V - centre[1])
    inside = ((x / a) ** 2 + (y / b) ** 2 <= 1.0).astype(float)
    n = 2 * r + 1
    return inside.reshape(n, ss, n, ss).mean(axis=(1, 3)), (u0, v0)
