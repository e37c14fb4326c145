"""
Sphere targets (thesis §2.3): a sphere of radius ``target.radius`` centred at the origin.

Extractor ``sphere`` (:mod:`.extraction`: the ellipse moments of its image);
families :data:`.families.SPHERE_FAMILIES`.
"""

from __future__ import annotations

import numpy as np

from . import view
from .config import SphereExtractionConfig, SphereTargetConfig
from .extraction import lost_sphere, SphereExtractionStage
from .families import SPHERE_FAMILIES, SPHERE_LABELS, SphereControlFamily
from ..base.kind import TargetKind
from ..base.target import Target
from ...sim.scene import Sphere


__all__ = ['KIND', 'SPHERE_FAMILIES', 'SPHERE_LABELS', 'SphereControlFamily',
           'SphereExtractionStage']


def build_target(kind: str, t: SphereTargetConfig) -> Target:
    """Return the sphere of radius ``target.radius`` at the origin."""
    R = float(t.radius)
    return Target('sphere', kind, Sphere(np.zeros(3), R), radius=R)


def make_extraction(e: SphereExtractionConfig, target: Target, camera,
                    cTo_desired) -> SphereExtractionStage:
    """Return the sphere extractor."""
    return SphereExtractionStage(threshold=e.dots_threshold, min_area=e.sphere_min_area,
                                 truncated=e.sphere_truncated)


def configure_extraction(stage: SphereExtractionStage, e: SphereExtractionConfig) -> None:
    """Apply the live-changeable ``feature_extractor`` parameters."""
    stage.configure(threshold=e.dots_threshold, min_area=e.sphere_min_area,
                    truncated=e.sphere_truncated)


def lost_measurement(target: Target):
    """Return the sphere's moments lost (NaN, quality 0)."""
    return lost_sphere()


def target_distance(target: Target, cTo: np.ndarray) -> float:
    """Return the camera's distance to the sphere's surface."""
    return float(np.linalg.norm(cTo[:3, 3]) - target.radius)


def in_view(target: Target, camera, cTo: np.ndarray) -> bool:
    """Return True when the sphere's centre is inside the image."""
    return bool(np.all(camera.visible(cTo[:3, 3][None, :])))


KIND = TargetKind('sphere', ('sphere',), build_target, (SphereControlFamily,), 'sphere',
                  make_extraction, configure_extraction, lost_measurement, target_distance,
                  in_view=in_view,
                  outline=view.outline, markers=view.markers,
                  target_config=SphereTargetConfig, extraction_config=SphereExtractionConfig)
