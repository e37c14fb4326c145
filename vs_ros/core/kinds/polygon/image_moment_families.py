"""
Planar-region (polygon) families from the classical image moments (perspective camera).

* ``polygon_image_moments`` — ``s = (x_g, y_g, a_n, α, I_a, I_st)``
  (Chaumette 2004, Tahri–Chaumette 2005; thesis §2.4.3): the centroid, the
  normalised area ``a_n = Z*√(a*/a)``, the orientation
  ``α = ½ atan2(2μ11, μ20 − μ02)`` (an angle) and two invariants of the
  second-order centred moments — the affine invariant (thesis 2.92/2.93)
  and Tahri's scale/translation invariant — from the region's raw image
  moments ``m_ij`` up to order 3
  (:mod:`vs_ros.core.features.region_image_moments`).  The first four
  control ``v_x, v_y, v_z, ω_z``; the two invariants bring ``ω_x, ω_y``
  (six DOF for a region without central symmetry).

The plane estimate ``n̂`` of ``L`` (``1/Z = Â x + B̂ y + Ĉ``) comes from
``depth.source`` as for ``polygon_spherical_moments``
(:mod:`.families`): ``ground_truth``, ``constant`` (fronto-parallel at
``depth.constant``) or ``desired`` (``n*/k``, ``k = depth.scale``).
"""

from __future__ import annotations

import numpy as np

from .extraction import image_moments_from_measurement
from .families import PolygonControlFamily
from ...features.base import Feature, FeatureError
from ...features.image_moments import planar_polygon_moments
from ...features.planar_regions import polygon_plane
from ...features.region_image_moments import IMAGE_MOMENT_ORDER, PlanarRegionImageMoments

#: the image-moment polygon families (perspective only)
IMAGE_MOMENT_FAMILIES = ('polygon_image_moments',)

__all__ = ['IMAGE_MOMENT_FAMILIES', 'PolygonImageMomentFamily']


class PolygonImageMomentFamily(PolygonControlFamily):
    """Polygon region, image moments ``(x_g, y_g, a_n, α, I_a, I_st)``; see the module."""

    names = IMAGE_MOMENT_FAMILIES
    perspective_only = IMAGE_MOMENT_FAMILIES

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        self._feature = PlanarRegionImageMoments()

    @property
    def feature(self) -> Feature:
        """Return the feature-library object."""
        return self._feature

    def _truth(self, cTo: np.ndarray):
        """Return ``(s, image moments up to order 3)`` of the true region."""
        m = planar_polygon_moments(self.target.polygon_in_camera(cTo), IMAGE_MOMENT_ORDER)
        return self._feature.from_moments(m), m

    def set_desired(self, cTo_star):
        """Fix the desired pose (``a*``, ``Z*``, plane); return ``(s*, L*)``."""
        cP = self.target.polygon_in_camera(cTo_star)
        self._n_star = polygon_plane(cP)
        m = planar_polygon_moments(cP, IMAGE_MOMENT_ORDER)
        s = self._feature.set_desired(m, self._n_star)
        return s, self._feature.interaction_matrix(s, (m, self._n_star))

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from the measured pixel image moments of the region."""
        self.check_camera(camera)
        if not meas.valid:
            raise FeatureError('the polygon is lost')
        m = image_moments_from_measurement(meas, camera.intrinsics)
        s = self._feature.from_moments(m)
        return s, self._feature.interaction_matrix(s, (m, self._plane(cTo_true)))
