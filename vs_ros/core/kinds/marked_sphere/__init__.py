"""
Marked spheres (thesis §3.4): a sphere with two marks, ``cc_sphere`` or ``special_sphere``.

P1 = (0, 0, −R) and P3 = P1 + (0, d, 0) on the tangent (CC, ``d`` =
``target.mark_distance``, 0 = R/2), or P2 = R(0, −sin β, −cos β) (special,
β = ``target.mark_angle``).  The simulator's objects and the feature
library's :class:`~vs_ros.core.features.marked_spheres.MarkedSphere` use this
same frame (a test checks it).  Extractor ``marked_sphere``
(:mod:`.extraction`); families :data:`.families.MARKED_FAMILIES`.
"""

from __future__ import annotations

import numpy as np

from . import view
from .config import MarkedSphereExtractionConfig, MarkedSphereTargetConfig
from .extraction import MarkedSphereExtractionStage
from .families import MARKED_FAMILIES, MarkedSphereControlFamily
from ..base.kind import TargetKind
from ..base.target import Target
from ..sphere import target_distance
from ..sphere.extraction import lost_sphere
from ...features.marked_spheres import MarkedSphere
from ...sim.scene import CCSphere, SpecialSphere
from ...vision.measurement import Measurement


__all__ = ['KIND', 'MARKED_FAMILIES', 'MarkedSphereControlFamily', 'MarkedSphereExtractionStage']


def build_target(kind: str, t: MarkedSphereTargetConfig) -> Target:
    """Return the CC or special marked sphere of ``target.*``."""
    R = float(t.radius)
    if kind == 'cc_sphere':
        d = float(t.mark_distance) or R / 2.0
        return Target('marked_sphere', kind, CCSphere(R, tangent_length=d), radius=R,
                      marked=MarkedSphere.cc(R, d))
    beta = float(t.mark_angle)
    return Target('marked_sphere', kind, SpecialSphere(R, angle=beta), radius=R,
                  marked=MarkedSphere.special(R, beta))


def make_extraction(e: MarkedSphereExtractionConfig, target: Target, camera,
                    cTo_desired) -> MarkedSphereExtractionStage:
    """Return the marked-sphere extractor, its reference the desired image of the marks."""
    ref = camera.project(target.camera_points(cTo_desired))
    if not np.isfinite(ref).all():
        raise ValueError('the desired pose does not image every target point')
    return MarkedSphereExtractionStage(ref, max_jump_px=e.tracker_max_jump_px,
                                       threshold=e.dots_threshold,
                                       min_area=e.sphere_min_area,
                                       truncated=e.sphere_truncated)


def configure_extraction(stage: MarkedSphereExtractionStage,
                         e: MarkedSphereExtractionConfig) -> None:
    """Apply the live-changeable ``feature_extractor`` parameters."""
    stage.configure(threshold=e.dots_threshold, min_area=e.sphere_min_area,
                    truncated=e.sphere_truncated)


def lost_measurement(target: Target) -> Measurement:
    """Return the sphere's moments and both marks lost (NaN, quality 0)."""
    n = target.n_points
    return lost_sphere() + Measurement.from_points(np.full((n, 2), np.nan),
                                                   np.zeros(n, dtype=bool), prefix='mark')


def in_view(target: Target, camera, cTo: np.ndarray) -> bool:
    """Return True when both marks face the camera and they and the centre are in the image."""
    if not target.view(cTo).marks_visible():
        return False
    P = np.vstack([cTo[:3, 3], target.camera_points(cTo)])
    return bool(np.all(camera.visible(P)))


KIND = TargetKind('marked_sphere', ('cc_sphere', 'special_sphere'), build_target,
                  (MarkedSphereControlFamily,), 'marked_sphere', make_extraction,
                  configure_extraction, lost_measurement, target_distance, in_view=in_view,
                  outline=view.outline, markers=view.markers,
                  target_config=MarkedSphereTargetConfig,
                  extraction_config=MarkedSphereExtractionConfig)
