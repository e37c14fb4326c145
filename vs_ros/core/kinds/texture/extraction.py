"""
Stage 1 for textured targets: image → the reduced photometric system (``photometric``).

The dense feature (:mod:`vs_ros.core.features.luminance`: ``luminance`` or
``luminance_spherical``, ``photometric.feature``) is computed here, where the
image is: ``s = I`` at ~66 000 pixels (320×240), the gradients, ``e = I − I*``
and the interaction matrix ``M`` of ``photometric.law`` — ``L*`` (built once per
desired image), the current ``L`` or ``(L + L*)/2``.  What leaves the stage
is the reduced system only: ``H = MᵀM`` (its 21 upper entries), ``g = Mᵀe``
(6), ``Σe²`` and the pixel count — 29 numbers, ``<feature>.H00 …``, instead
of ``N`` intensities and ``N × 6`` matrix entries (3 MB a frame at 320×240 in
float64).  The control family (:mod:`.families`) turns it into the
Levenberg–Marquardt step.

The desired image ``I*`` is rendered from the target model (texture, plane
size, supersampling, background) at the desired pose through the camera of
the CameraInfo, without noise, blur or lighting change: the image the
simulator's camera sees there (ViSP's example acquires it the same way).
"""

from __future__ import annotations

import numpy as np

from ...features.base import FeatureError
from ...features.luminance import Luminance, LuminanceSpherical
from ...geometry.se3 import inv
from ...sim.textured_plane import TexturedPlaneRenderer
from ...vision.measurement import Measurement

__all__ = ['PhotometricExtractionStage', 'system_labels', 'FEATURES', 'LAWS']

FEATURES = {'luminance': Luminance, 'luminance_spherical': LuminanceSpherical}
LAWS = ('desired', 'current', 'mean')
_UPPER = [(i, j) for i in range(6) for j in range(i, 6)]


def system_labels(feature: str) -> tuple[str, ...]:
    """Return the 29 labels of the reduced system of ``feature``."""
    return (tuple(f'{feature}.H{i}{j}' for i, j in _UPPER)
            + tuple(f'{feature}.g{i}' for i in range(6)) + (f'{feature}.e2', f'{feature}.n'))


def unpack_system(values: np.ndarray):
    """``(H (6, 6), g (6,), Σe², n)`` of a reduced-system measurement's values (29,)."""
    v = np.asarray(values, dtype=float)
    H = np.zeros((6, 6))
    for k, (i, j) in enumerate(_UPPER):
        H[i, j] = H[j, i] = v[k]
    return H, v[21:27].copy(), float(v[27]), float(v[28])


class PhotometricExtractionStage:
    """Dense photometric feature → reduced system (module docstring)."""

    def __init__(self, plane, camera, cTo_desired, feature: str = 'luminance',
                 depth: float = 1.0, border: int = 10, law: str = 'desired',
                 supersample: int = 1, background: float = 0.0):
        """Build the feature for ``camera`` and the desired image of ``plane`` at ``cTo*``."""
        if feature not in FEATURES:
            raise ValueError(f'photometric.feature must be one of {tuple(FEATURES)}, got '
                             f'{feature!r}')
        if law not in LAWS:
            raise ValueError(f'photometric.law must be one of {LAWS}, got {law!r}')
        self.feature_name = feature
        self.law = law
        self.camera = camera
        self.plane = plane
        self._render = {'supersample': supersample, 'background': background}
        self.feature = FEATURES[feature](camera, depth=depth, border=border)
        self.labels = system_labels(feature)
        self.set_desired_pose(cTo_desired)
        self.last_error2 = float('nan')

    def set_desired_pose(self, cTo_desired) -> None:
        """Render ``I*`` at the desired pose; fix ``s*`` and ``L*``."""
        r = TexturedPlaneRenderer(self.camera, self.plane, **self._render)
        self.set_desired_image(r.render(inv(np.asarray(cTo_desired, dtype=float)),
                                        lighting=False))

    def set_desired_image(self, image) -> None:
        """Use ``image`` (mono8 or float, the camera's size) as ``I*`` (a taught goal)."""
        ref = self.feature.sample(image)
        self.desired = ref
        self.L_star = self.feature.interaction_matrix(ref)

    def configure(self, **_) -> None:
        """Nothing is live-changeable (the feature and law are fixed at construction)."""

    def reset(self) -> None:
        """Nothing to forget: each frame stands alone."""

    def system(self, gray):
        """``(H, g, Σe²)`` of one frame (FeatureError on a bad image)."""
        s = self.feature.sample(gray)
        e = self.feature.error(s, self.desired)
        if self.law == 'desired':
            M = self.L_star
        elif self.law == 'current':
            M = self.feature.interaction_matrix(s)
        else:
            M = self.feature.interaction_matrix(s)
            M += self.L_star
            M *= 0.5
        return M.T @ M, M.T @ e, float(e @ e)

    def process(self, gray: np.ndarray) -> Measurement:
        """One grey frame → the reduced system as a 29-entry :class:`Measurement` (lost: NaN)."""
        try:
            H, g, e2 = self.system(gray)
        except FeatureError:
            return lost_system(self.feature_name)
        self.last_error2 = e2
        vals = np.concatenate([[H[i, j] for i, j in _UPPER], g, [e2, float(self.feature.size)]])
        return Measurement(self.labels, vals, np.ones(len(vals)))


def lost_system(feature: str) -> Measurement:
    """Return the reduced system with every entry lost (NaN, quality 0)."""
    n = len(system_labels(feature))
    return Measurement(system_labels(feature), np.full(n, np.nan), np.zeros(n))
