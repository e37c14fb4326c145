"""
Marked-sphere feature families (thesis §3.4): ``s_n``, Cowan's ``s_cc``, ``(c*t_c/R, θu)``.

The measurement is the sphere's ellipse moments plus the two marks
(:mod:`.extraction`); the features are built from the desired image
(:meth:`set_desired` first).
"""

from __future__ import annotations

from ..base.family import ControlFamily
from ..sphere.families import sphere_centre_from_measurement
from ...features.base import Feature, FeatureError
from ...features.marked_spheres import (MarkedSphereCowan, MarkedSphereImage, MarkedSphereSn,
                                        MarkedSphereTranslation)

MARKED_FAMILIES = ('marked_sphere_sn', 'marked_sphere_cowan', 'marked_sphere_translation')


class MarkedSphereControlFamily(ControlFamily):
    """Marked-sphere families (thesis §3.4): s_n, Cowan's s_cc, (c*t_c/R, θu)."""

    kind = 'marked_sphere'
    names = MARKED_FAMILIES

    _CLASSES = {'marked_sphere_sn': MarkedSphereSn, 'marked_sphere_cowan': MarkedSphereCowan,
                'marked_sphere_translation': MarkedSphereTranslation}

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        if name == 'marked_sphere_cowan' and target.type != 'cc_sphere':
            raise ValueError('marked_sphere_cowan (s_cc) needs a cc_sphere target')
        self._feature: Feature | None = None

    def uses_pose(self) -> bool:
        """Return False: ``L`` uses the measured sphere (and the radius estimate R̂) only."""
        return False

    @property
    def feature(self) -> Feature:
        """Return the feature-library object (built from the desired image)."""
        if self._feature is None:
            raise FeatureError('the marked-sphere features need set_desired() first')
        return self._feature

    def labels(self) -> tuple[str, ...]:
        """Return the component names (known without a desired pose)."""
        return {'marked_sphere_sn': ('Ox/R', 'Oy/R', 'Oz/R', 'tux', 'tuy', 'tuz'),
                'marked_sphere_translation': ('tx/R', 'ty/R', 'tz/R', 'tux', 'tuy', 'tuz'),
                'marked_sphere_cowan': ('r', 'osx', 'osy', 'osz', 'zeta_x', 'zeta_y',
                                        'zeta_z')}[self.name]

    @property
    def R_hat(self) -> float:
        """Return the radius used in ``L`` (``radius.estimate``, 0 = the true radius)."""
        return self.radius_estimate or self.target.radius

    def set_desired(self, cTo_star):
        """Fix the desired pose; return ``(s*, L*)`` with the true radius."""
        view = self.target.view(cTo_star)
        self._feature = self._CLASSES[self.name].from_desired(view)
        s = self._feature.from_geometry(view)
        return s, self._feature.interaction_matrix(s, self.target.radius)

    def from_truth(self, cTo):
        """``s`` from the true marked sphere."""
        return self.feature.from_geometry(self.target.view(cTo))

    def compute_truth(self, cTo):
        """``(s, L)`` from ground-truth geometry."""
        s = self.from_truth(cTo)
        return s, self.feature.interaction_matrix(s, self.R_hat)

    def compute(self, meas, camera, cTo_true):
        """``(s, L)`` from the sphere moments and the two marks."""
        s_n1, _ = sphere_centre_from_measurement(meas, camera)
        uv, valid = meas.points(2, prefix='mark')
        if not valid.all():
            raise FeatureError('a mark is lost')
        ps = camera.lift(uv)
        kind = 'cc' if self.target.type == 'cc_sphere' else 'special'
        s = self.feature.from_image(MarkedSphereImage(s_n1, ps[0], ps[1], kind))
        return s, self.feature.interaction_matrix(s, self.R_hat)
