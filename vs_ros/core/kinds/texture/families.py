"""
Control families of textured targets: the Levenberg–Marquardt step of the reduced system.

``luminance`` and ``luminance_spherical`` (:mod:`vs_ros.core.features.luminance`)
arrive from the extractor as their reduced system ``H = MᵀM``, ``g = Mᵀe``
(:mod:`.extraction`).  The family's value is ViSP's damped step (Collewet &
Marchand 2011 eq. 17; ``photometricVisualServoingWithoutVpServo.cpp``)::

    s = δ = (μ_k diag(H) + H)⁻¹ g,   s* = 0,   L = I₆

with ``μ_k`` from ``lm.mu`` (:class:`~vs_ros.core.control.levenberg_marquardt.MuSchedule`;
``k`` counts the frames computed since the desired features were set: the
commands, in lockstep).  The controller's classical law ``v = −λ L⁺ (s − s*)``
on it is then exactly ``v = −λ (μ diag(H) + H)⁻¹ Mᵀe``, ViSP's command,
with any of its laws; ``L = I₆`` is the first-order rate of ``δ`` itself
(``δ̇ ≈ M⁺ L v ≈ v``), and ``‖s − s*‖`` is the estimated remaining pose error
(m and rad), a stop rule independent of the texture's contrast.  With
``photometric.law: desired``, ``diag(H) = diag(H*)`` as in ViSP.
"""

from __future__ import annotations

import numpy as np

from .extraction import system_labels, unpack_system
from ..base.family import ControlFamily
from ...control.levenberg_marquardt import MuSchedule
from ...features.base import Feature, FeatureError

__all__ = ['TEXTURE_FAMILIES', 'LuminanceFamily']

TEXTURE_FAMILIES = ('luminance', 'luminance_spherical')
_LABELS = ('dvx', 'dvy', 'dvz', 'dwx', 'dwy', 'dwz')


class _Step(Feature):
    """The six components of the damped step (labels only)."""

    name = 'luminance_step'
    cameras = frozenset({'perspective', 'unified', 'fisheye'})

    def labels(self):
        """Return the six labels."""
        return _LABELS

    def from_geometry(self, geometry):
        """Photometric features need an image (no geometry)."""
        raise FeatureError('photometric features are computed from an image')

    def interaction_matrix(self, s, estimates=None):
        """Return ``I₆`` (module docstring)."""
        return np.eye(6)


class LuminanceFamily(ControlFamily):
    """The damped Gauss–Newton step of a dense photometric feature (module docstring)."""

    kind = 'texture'
    names = TEXTURE_FAMILIES
    perspective_only = ('luminance',)

    def __init__(self, name, target, depth_source='ground_truth', depth_constant=0.8,
                 radius_estimate=0.0, mu=(0.01, 1e-4, 89), **_):
        super().__init__(name, target, depth_source, depth_constant, radius_estimate)
        self._feature = _Step()
        self._labels = system_labels(name)
        self.set_mu(mu)
        self.k = 0
        self.last_error2 = float('nan')

    def set_mu(self, mu) -> None:
        """Set ``lm.mu`` = ``[initial, final, switch_after]``."""
        a, b, c = (float(x) for x in mu)
        if c != round(c):
            raise ValueError(f'lm.mu: the switch must be a whole number of commands, got {c}')
        self.mu = MuSchedule(a, b, int(c))

    @property
    def feature(self):
        """Return the step's labels-only feature."""
        return self._feature

    def uses_pose(self) -> bool:
        """Return False: the image gives everything."""
        return False

    def set_desired(self, cTo_star):
        """``s* = 0``, ``L* = I₆``; restart the μ schedule's count."""
        self.k = 0
        return np.zeros(6), np.eye(6)

    def from_truth(self, cTo):
        """Photometric features need an image."""
        raise FeatureError('photometric features are computed from an image')

    compute_truth = from_truth

    def compute(self, meas, camera, cTo_true):
        """``(δ, I₆)`` from the reduced system; FeatureError when it is lost or singular."""
        self.check_camera(camera)
        try:
            v = meas.get(self._labels)
        except ValueError as exc:       # another feature's system (photometric.feature)
            raise FeatureError(f'{self.name}: {exc} (photometric.feature must be '
                               f'{self.name})') from None
        if not (np.isfinite(v).all() and v[-1] > 0):
            raise FeatureError(f'{self.name}: the photometric system is lost')
        H, g, e2, _ = unpack_system(v)
        A = self.mu(self.k) * np.diag(np.diag(H)) + H
        try:
            d = np.linalg.solve(A, g)
        except np.linalg.LinAlgError:
            raise FeatureError(f'{self.name}: the damped system is singular') from None
        if not np.isfinite(d).all():
            raise FeatureError(f'{self.name}: the damped system is singular')
        self.k += 1
        self.last_error2 = e2
        return d, np.eye(6)
