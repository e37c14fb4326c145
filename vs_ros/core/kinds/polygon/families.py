"""
Planar-region (polygon) feature families bound to a target (thesis §2.4).

* ``polygon_spherical_moments`` — ``s = (g_x, g_y, a_s, r2, r3, φ_z)`` from the
  spherical moments of the region's image (any central camera):
  three rotation invariants ``a_s = 1/√m000``, ``r2 = tr(μ²)/(tr μ)²`` and
  ``r3 = ‖T‖²/m000⁵`` (interaction ``[L_v 0]``, thesis Table 2.3) for the
  translation, and the centroid ``g_x, g_y`` (2.82–2.84) with the
  orientation ``φ_z`` (2.97, an angle) for the rotation: six DOF
  (:mod:`vs_ros.core.features.planar_regions`).

The matrices need the region's plane ``n·P = 1`` (thesis 2.71; ``n = a`` for a
planar object), from ``depth.source``:

* ``ground_truth`` — the simulator's pose;
* ``constant`` — a fronto-parallel plane at ``depth.constant``:
  ``n̂ = (0, 0, 1/Ẑ)`` (the analogue of the points' constant depth §3.1.2);
* ``desired`` — the plane at the desired pose, ``n̂ = n*/k`` (``k`` =
  ``depth.scale``, the plane's distance scaled as in §3.2).
"""

from __future__ import annotations

import numpy as np

from .extraction import polygon_moments_from_measurement
from ..base.family import ControlFamily
from ...features.base import Feature, FeatureError
from ...features.planar_regions import (MOMENT_ORDER, PlanarRegionSphericalMoments,
                                        RigidPolygonMoments)

#: planar-region (polygon) families (thesis §2.4; this module and :mod:`.image_moment_families`)
POLYGON_FAMILIES = ('polygon_spherical_moments', 'polygon_image_moments')

__all__ = ['POLYGON_FAMILIES', 'PolygonControlFamily']


class PolygonControlFamily(ControlFamily):
    """Polygon-region families: spherical moments ``(g_x, g_y, a_s, r2, r3, φ_z)``."""

    kind = 'polygon'
    names = ('polygon_spherical_moments',)

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        self._feature = PlanarRegionSphericalMoments()
        self._n_star: np.ndarray | None = None
        # the polygon's quadrature, built once in the object frame (a pose moves its nodes)
        self._region = RigidPolygonMoments(target.polygon)

    @property
    def feature(self) -> Feature:
        """Return the feature-library object."""
        return self._feature

    def _plane(self, cTo_true: np.ndarray | None) -> np.ndarray:
        """Return the plane estimate ``n̂`` of the configured ``depth.source``."""
        if self.depth_source == 'ground_truth':
            if cTo_true is None:
                raise FeatureError('ground-truth plane requested but no camera pose is known')
            return self._region.plane(cTo_true)
        if self.depth_source == 'desired':
            if self._n_star is None:
                raise FeatureError('the desired plane is unknown before set_desired()')
            return self._n_star / self.depth_scale
        return np.array([0.0, 0.0, 1.0 / self.depth_constant])

    def _truth(self, cTo: np.ndarray):
        """Return ``(s, moments up to order 5)`` of the true region."""
        m = self._region.moments(cTo, MOMENT_ORDER)
        return self._feature.from_moments(m), m

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` with the true desired plane."""
        self._n_star = self._region.plane(cTo_star)
        s, m = self._truth(cTo_star)
        return s, self._feature.interaction_matrix(s, (m, self._n_star))

    def from_truth(self, cTo):
        """``s`` from the true region."""
        return self._truth(cTo)[0]

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry, with the configured plane estimate."""
        s, m = self._truth(cTo)
        return s, self._feature.interaction_matrix(s, (m, self._plane(cTo)))

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from the measured spherical moments of the region."""
        self.check_camera(camera)
        if not meas.valid:
            raise FeatureError('the polygon is lost')
        m = polygon_moments_from_measurement(meas)
        s = self._feature.from_moments(m)
        return s, self._feature.interaction_matrix(s, (m, self._plane(cTo_true)))
