"""
3D-circle feature families bound to a target (thesis §2.5).

* ``circle_ellipse_moments`` — Chaumette's ``s1 = (g_x, g_y, 4n20, 4n11, 4n02)``
  of the perspective ellipse (thesis 2.110), from the measured image moments
  (perspective camera only);
* ``circle_spherical_moments`` — ``s_n1 = (η g_d, φ_x, φ_y)`` (2.113), and
  ``circle_spherical_moments_yz`` — ``s_n2 = (η g_d, φ_y, φ_z)`` (2.114), from
  the spherical moments of the disc's image (any central camera).  ``φ_z`` is
  undefined when the image is isotropic about the optical axis (e.g. a
  fronto-parallel circle centred on it), so s_n2 needs other desired poses.

Five components: a circle's image does not change under the rotation about
its own axis, so five DOF are controlled (``controller.dof`` can drop one).

The matrices need the circle's plane ``n = n_P/(n_P·O)`` (``n·P = 1``, thesis
2.109, F.2), from ``depth.source``:

* ``ground_truth`` — the simulator's pose;
* ``constant`` — a fronto-parallel plane at ``depth.constant``:
  ``n̂ = (0, 0, 1/Ẑ)`` (the analogue of the points' constant depth §3.1.2);
* ``desired`` — the plane at the desired pose, ``n̂ = n*/k`` (``k`` =
  ``depth.scale``, the plane's distance scaled as in §3.2).
"""

from __future__ import annotations

import numpy as np

from .extraction import CIRCLE_LABELS, moments_from_measurement
from ..base.family import ControlFamily
from ...features.base import Feature, FeatureError
from ...features.circles import (circle_plane, circle_spherical_moments, CircleEllipseMoments,
                                 CircleSphericalMoments)

#: 3D-circle families (thesis §2.5)
CIRCLE_FAMILIES = ('circle_ellipse_moments', 'circle_spherical_moments',
                   'circle_spherical_moments_yz')

__all__ = ['CIRCLE_FAMILIES', 'CircleControlFamily']


class CircleControlFamily(ControlFamily):
    """Circle families: ellipse moments s1 (2.110), spherical s_n1 (2.113) or s_n2 (2.114)."""

    kind = 'circle'
    names = CIRCLE_FAMILIES
    perspective_only = ('circle_ellipse_moments',)

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        if name == 'circle_ellipse_moments':
            self._feature = CircleEllipseMoments()
        else:
            self._feature = CircleSphericalMoments('yz' if name.endswith('_yz') else 'xy')
        self._n_star: np.ndarray | None = None

    @property
    def feature(self) -> Feature:
        """Return the feature-library object."""
        return self._feature

    @property
    def spherical(self) -> bool:
        """Return True for the spherical-moment families."""
        return isinstance(self._feature, CircleSphericalMoments)

    def _plane(self, cTo_true: np.ndarray | None) -> np.ndarray:
        """Return the plane estimate ``n̂`` of the configured ``depth.source``."""
        if self.depth_source == 'ground_truth':
            if cTo_true is None:
                raise FeatureError('ground-truth plane requested but no camera pose is known')
            return circle_plane(self.target.circle_in_camera(cTo_true))
        if self.depth_source == 'desired':
            if self._n_star is None:
                raise FeatureError('the desired plane is unknown before set_desired()')
            return self._n_star / self.depth_scale
        return np.array([0.0, 0.0, 1.0 / self.depth_constant])

    def _L(self, s: np.ndarray, moments: dict | None, n: np.ndarray) -> np.ndarray:
        if self.spherical:
            return self._feature.interaction_matrix(s, (moments, n))
        return self._feature.interaction_matrix(s, n)

    def _truth(self, cTo: np.ndarray):
        """Return ``(s, moments up to order 4 or None)`` of the true circle."""
        c = self.target.circle_in_camera(cTo)
        if self.spherical:
            m = circle_spherical_moments(c, 4)
            return self._feature.from_moments(m), m
        return self._feature.from_geometry(c), None

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` with the true desired plane."""
        self._n_star = circle_plane(self.target.circle_in_camera(cTo_star))
        s, m = self._truth(cTo_star)
        return s, self._L(s, m, self._n_star)

    def from_truth(self, cTo):
        """``s`` from the true circle."""
        return self._truth(cTo)[0]

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry, with the configured plane estimate."""
        s, m = self._truth(cTo)
        return s, self._L(s, m, self._plane(cTo))

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from the measured image moments (s1) or spherical moments (s_n1, s_n2)."""
        self.check_camera(camera)
        if not meas.valid:
            raise FeatureError('the circle is lost')
        if self.spherical:
            m = moments_from_measurement(meas)
            s = self._feature.from_moments(m)
        else:
            m = None
            mu = camera.moments_to_metric(*meas.get(CIRCLE_LABELS))
            s = self._feature.from_ellipse_moments(mu)
        return s, self._L(s, m, self._plane(cTo_true))
