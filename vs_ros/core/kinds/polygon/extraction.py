"""
Stage 1 for planar polygon regions: image → the spherical and image moments of the region.

:class:`PolygonExtractionStage` takes the largest blob (a filled planar
region; :func:`vision.blobs.extract_region`), with the anti-aliasing coverage
of its rim, and measures its spherical moments ``m_ijk`` up to order 5
(thesis 2.61, with the camera's area weight 2.63/2.64/D.7:
:mod:`vision.spherical_moments`), the inputs of the six-DOF region features
of :mod:`~vs_ros.core.features.planar_regions` for any central camera; order
5 because the rows of the third-order moments need it (2.71).  It also
measures the region's raw image moments ``M_ij = ∬ u^i v^j du dv`` in pixels
up to order 3 (``im.ij``; each pixel integrated exactly over its unit square,
so ``u² → u² + 1/12``, ``u³ → u³ + u/4``), the inputs of the perspective
image-moment features (Chaumette 2004) once converted to metric by
:func:`metric_image_moments`.

All or nothing: a region that is absent, too small, cut by the image border
or reaching pixels the camera cannot lift (dead zone, outside the field of
view) is reported lost — every entry NaN with quality 0 — since any part of
it missing changes every moment.
"""

from __future__ import annotations

from math import comb

import numpy as np

from ..circle.extraction import CircleExtractionStage
from ...features.image_moments import image_moment_exponents
from ...features.moments import moment_exponents
from ...features.planar_regions import MOMENT_ORDER
from ...vision.blobs import extract_region
from ...vision.measurement import Measurement
from ...vision.spherical_moments import spherical_moments

POLYGON_EXPONENTS = tuple(moment_exponents(MOMENT_ORDER))
#: the region's spherical moments ``m_ijk`` (``pm.ijk``), up to order 5
POLYGON_MOMENT_LABELS = tuple(f'pm.{i}{j}{k}' for (i, j, k) in POLYGON_EXPONENTS)
#: order of the raw image moments measured (the order-2 centred rows need 3)
IMAGE_MOMENT_ORDER = 3
IMAGE_EXPONENTS = tuple(image_moment_exponents(IMAGE_MOMENT_ORDER))
#: the region's raw image moments ``M_ij`` in pixels (``im.ij``), up to order 3
IMAGE_MOMENT_LABELS = tuple(f'im.{i}{j}' for (i, j) in IMAGE_EXPONENTS)
POLYGON_LABELS = POLYGON_MOMENT_LABELS + IMAGE_MOMENT_LABELS


def lost_polygon() -> Measurement:
    """Return the all-lost measurement of the polygon extractor."""
    n = len(POLYGON_LABELS)
    return Measurement(POLYGON_LABELS, np.full(n, np.nan), np.zeros(n))


def polygon_moments_from_measurement(meas: Measurement) -> dict:
    """Return the spherical moments ``{(i, j, k): m_ijk}`` of a polygon measurement."""
    return {e: float(v) for e, v in zip(POLYGON_EXPONENTS, meas.get(POLYGON_MOMENT_LABELS))}


def pixel_image_moments(coverage: np.ndarray, origin, order: int = IMAGE_MOMENT_ORDER) -> dict:
    """
    Return the pixel moments ``{(i, j): M_ij}``, ``M_ij = ∬ c u^i v^j du dv``, to order <= 3.

    ``c`` is the coverage, constant over each unit pixel square centred on
    its integer coordinates, which is integrated exactly:
    ``∫ u^a du = u^a + (0, 0, 1/12, u/4)[a]`` over ``[u − ½, u + ½]``.
    """
    if not 0 <= int(order) <= 3:
        raise ValueError(f'pixel moments are implemented up to order 3, got {order}')
    c = np.asarray(coverage, dtype=float)
    u = origin[0] + np.arange(c.shape[1], dtype=float)
    v = origin[1] + np.arange(c.shape[0], dtype=float)

    def powers(t):
        return [np.ones_like(t), t, t * t + 1.0 / 12.0, t ** 3 + 0.25 * t]

    pu, pv = powers(u), powers(v)
    return {(i, j): float(pv[j] @ c @ pu[i]) for (i, j) in image_moment_exponents(order)}


def metric_image_moments(M: dict, intrinsics) -> dict:
    """
    Convert pixel moments ``M_ij`` to metric ``m_ij`` (``x = (u − u0)/fu``, thesis 1.9).

    ``m_ij = Σ_kl C(i,k) C(j,l) (−u0)^(i−k) (−v0)^(j−l) M_kl / (fu^(i+1) fv^(j+1))``
    (``dx dy = du dv/(fu fv)``; zero skew).
    """
    fu, fv, u0, v0 = intrinsics.fu, intrinsics.fv, intrinsics.u0, intrinsics.v0
    out = {}
    for (i, j) in M:
        acc = sum(comb(i, k) * comb(j, q) * (-u0) ** (i - k) * (-v0) ** (j - q) * M[(k, q)]
                  for k in range(i + 1) for q in range(j + 1))
        out[(i, j)] = float(acc / (fu ** (i + 1) * fv ** (j + 1)))
    return out


def image_moments_from_measurement(meas: Measurement, intrinsics) -> dict:
    """Return the metric image moments ``{(i, j): m_ij}`` (order 3) of a polygon measurement."""
    M = {e: float(v) for e, v in zip(IMAGE_EXPONENTS, meas.get(IMAGE_MOMENT_LABELS))}
    return metric_image_moments(M, intrinsics)


class PolygonExtractionStage(CircleExtractionStage):
    """Spherical (order 5) and pixel (order 3) moments of the filled region; see the module."""

    def __init__(self, camera, threshold: float | None = None, min_area: int = 20):
        super().__init__(camera, threshold, min_area)

    def _lost(self, reason: str) -> Measurement:
        self.reason = reason
        return lost_polygon()

    def process(self, gray: np.ndarray) -> Measurement:
        """One frame → the region's spherical and pixel moments (lost: NaN, quality 0)."""
        region = extract_region(gray, self.threshold, min_area=1)
        problem = self._problem(region)
        if problem is not None:
            return self._lost(problem)
        m = spherical_moments(region.coverage, region.origin, self.camera, MOMENT_ORDER)
        M = pixel_image_moments(region.coverage, region.origin)
        values = np.array([m[e] for e in POLYGON_EXPONENTS] + [M[e] for e in IMAGE_EXPONENTS])
        if not np.isfinite(values).all():
            return self._lost('not_finite')
        self.reason = 'ok'
        return Measurement(POLYGON_LABELS, values, np.ones(values.size))
