"""
Sphere feature families (thesis §2.3): ``s_n1 = O/R``, ``s_n2 = (ρ, θ, o_sz/r)``, classical s1.

The measurement is the ellipse moments of the sphere's image
(:mod:`.extraction`), turned into ``s_n1`` through the camera model
(thesis 2.56–2.58, any ξ ≤ 1); the radius used in ``L`` is
``radius.estimate`` (0 = the true radius).
"""

from __future__ import annotations

import numpy as np

from ..base.family import ControlFamily
from ...cameras.base import CameraModel
from ...features.base import Feature, FeatureError
from ...features.spheres import (EllipseMomentEstimates, limb_plane,
                                 sphere_centre_from_ellipse_moments, sphere_ellipse_moments,
                                 SphereCentre, SphereCylindrical, SphereEllipseMoments)
from ...vision.measurement import Measurement

SPHERE_FAMILIES = ('sphere_centre', 'sphere_cylindrical', 'sphere_s1')
SPHERE_LABELS = ('sphere.gu', 'sphere.gv', 'sphere.n20', 'sphere.n11', 'sphere.n02')


def sphere_centre_from_measurement(meas: Measurement, camera: CameraModel) -> np.ndarray:
    """``s_n1 = O/R`` from the measured ellipse moments (thesis 2.56–2.58, any ξ ≤ 1)."""
    vals = dict(zip(meas.labels, meas.values))
    try:
        px = [vals[k] for k in SPHERE_LABELS]
    except KeyError:
        raise FeatureError('the measurement has no sphere moments') from None
    if not np.isfinite(px).all():
        raise FeatureError('the sphere is lost')
    if camera.name == 'fisheye':
        raise FeatureError('sphere features through a fish-eye need spherical moments '
                           '(not produced by the ellipse extractor)')
    mu = np.array(camera.moments_to_metric(*px))
    return sphere_centre_from_ellipse_moments(mu, camera.xi or 0.0), mu


class SphereControlFamily(ControlFamily):
    """Sphere families (thesis §2.3): s_n1 = O/R, s_n2 = (ρ, θ, o_sz/r), classical s1."""

    kind = 'sphere'
    names = SPHERE_FAMILIES
    perspective_only = ('sphere_s1',)

    _CLASSES = {'sphere_centre': SphereCentre, 'sphere_cylindrical': SphereCylindrical,
                'sphere_s1': SphereEllipseMoments}

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        self._feature = self._CLASSES[name]()

    def uses_pose(self) -> bool:
        """Return False: ``L`` uses the measured sphere (and the radius estimate R̂) only."""
        return False

    @property
    def feature(self) -> Feature:
        """Return the feature-library object."""
        return self._feature

    @property
    def R_hat(self) -> float:
        """Return the radius used in ``L`` (``radius.estimate``, 0 = the true radius)."""
        return self.radius_estimate or self.target.radius

    def _value_from_centre(self, s_n1, mu=None):
        if self.name == 'sphere_centre':
            return s_n1
        if self.name == 'sphere_cylindrical':
            return self._feature.from_sphere_centre(s_n1)
        return SphereEllipseMoments.from_ellipse_moments(mu)

    def _L(self, s, s_n1, mu):
        if self.name != 'sphere_s1':
            return self._feature.interaction_matrix(s, self.R_hat)
        O_hat = self.R_hat * s_n1
        return self._feature.interaction_matrix(
            s, EllipseMomentEstimates(mu, limb_plane(O_hat, self.R_hat)))

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` with the true radius."""
        cO, R = self.target.sphere_in_camera(cTo_star)
        s = self._feature.from_geometry((cO, R))
        if self.name == 'sphere_s1':
            mu = sphere_ellipse_moments(cO, R, 0.0)
            return s, self._feature.interaction_matrix(
                s, EllipseMomentEstimates(mu, limb_plane(cO, R)))
        return s, self._feature.interaction_matrix(s, R)

    def from_truth(self, cTo):
        """``s`` from the true sphere."""
        return self._feature.from_geometry(self.target.sphere_in_camera(cTo))

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry."""
        cO, R = self.target.sphere_in_camera(cTo)
        s = self._feature.from_geometry((cO, R))
        mu = None
        if self.name == 'sphere_s1':
            mu = sphere_ellipse_moments(cO, R, 0.0)
        return s, self._L(s, cO / R, mu)

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from the measured ellipse moments."""
        self.check_camera(camera)
        s_n1, mu = sphere_centre_from_measurement(meas, camera)
        s = self._value_from_centre(s_n1, mu)
        return s, self._L(s, s_n1, mu)
