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
reported lost: every entry NaN with quality 0.  A ring must be a few pixels
wide in the image (≳ 3 px) for its rim to be found.
"""

from __future__ import annotations

import cv2
import numpy as np

from ...features.moments import moment_exponents
from ...vision.blobs import edge_points, extract_region, fit_ellipse, region_moments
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
                 min_visible_fraction: float = 0.9):
        if not 0.0 < float(min_visible_fraction) <= 1.0:
            raise ValueError(f'min_visible_fraction must be in (0, 1], got '
                             f'{min_visible_fraction}')
        self.camera = camera
        self.min_visible_fraction = float(min_visible_fraction)
        self.configure(threshold, min_area)
        #: why the last frame was lost ('ok' when it was not)
        self.reason = 'ok'

    def configure(self, threshold=None, min_area=20) -> None:
        """Change the threshold (None/negative = automatic) and the minimum area (px)."""
        self.threshold = None if threshold is None or threshold < 0 else float(threshold)
        if int(min_area) < 1:
            raise ValueError(f'min_area must be >= 1, got {min_area}')
        self.min_area = int(min_area)

    def reset(self) -> None:
        """Nothing to forget (kept for a uniform stage interface)."""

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
        return Measurement(REGION_LABELS, values, np.full(values.size, min(visible, 1.0)))
