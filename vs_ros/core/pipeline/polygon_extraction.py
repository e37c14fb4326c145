"""
Stage 1 for planar polygon regions: image → the spherical moments of the region.

:class:`PolygonExtractionStage` takes the largest blob (a filled planar
region; :func:`vision.blobs.extract_region`), with the anti-aliasing coverage
of its rim, and measures its spherical moments ``m_ijk`` up to order 5
(thesis 2.61, with the camera's area weight 2.63/2.64/D.7:
:mod:`vision.spherical_moments`), the inputs of the six-DOF region features
of :mod:`~vs_ros.core.features.planar_regions` for any central camera; order
5 because the rows of the third-order moments need it (2.71).

All or nothing: a region that is absent, too small, cut by the image border
or reaching pixels the camera cannot lift (dead zone, outside the field of
view) is reported lost — every entry NaN with quality 0 — since any part of
it missing changes every moment.
"""

from __future__ import annotations

import numpy as np

from .measurement import Measurement
from .region_extraction import CircleExtractionStage
from ..features.moments import moment_exponents
from ..features.planar_regions import MOMENT_ORDER
from ..vision.blobs import extract_region
from ..vision.spherical_moments import spherical_moments

POLYGON_EXPONENTS = tuple(moment_exponents(MOMENT_ORDER))
#: the region's spherical moments ``m_ijk`` (``pm.ijk``), up to order 5
POLYGON_LABELS = tuple(f'pm.{i}{j}{k}' for (i, j, k) in POLYGON_EXPONENTS)


def lost_polygon() -> Measurement:
    """Return the all-lost measurement of the polygon extractor."""
    n = len(POLYGON_LABELS)
    return Measurement(POLYGON_LABELS, np.full(n, np.nan), np.zeros(n))


def polygon_moments_from_measurement(meas: Measurement) -> dict:
    """Return the spherical moments ``{(i, j, k): m_ijk}`` of a polygon measurement."""
    return {e: float(v) for e, v in zip(POLYGON_EXPONENTS, meas.get(POLYGON_LABELS))}


class PolygonExtractionStage(CircleExtractionStage):
    """Spherical moments (order 5) of the filled region's image; see the module docstring."""

    def __init__(self, camera, threshold: float | None = None, min_area: int = 20):
        super().__init__(camera, threshold, min_area)

    def _lost(self, reason: str) -> Measurement:
        self.reason = reason
        return lost_polygon()

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame → the region's spherical moments (lost: NaN, quality 0)."""
        region = extract_region(gray, self.threshold, min_area=1)
        if region is None:
            return self._lost('no_blob')
        if region.area_px < self.min_area:
            return self._lost('too_small')
        if region.touches_border:
            return self._lost('border')
        if self._unliftable(region):
            return self._lost('dead_zone')
        m = spherical_moments(region.coverage, region.origin, self.camera, MOMENT_ORDER)
        values = np.array([m[e] for e in POLYGON_EXPONENTS])
        if not np.isfinite(values).all():
            return self._lost('not_finite')
        self.reason = 'ok'
        return Measurement(POLYGON_LABELS, values, np.ones(values.size))
