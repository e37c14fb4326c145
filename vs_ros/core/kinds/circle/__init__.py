"""
3D-circle targets (thesis §2.5): a filled disc or a ring.

Radius R = ``target.radius``, centre ``target.center`` and unit normal
``target.normal`` in the object frame: a filled disc (``target.width`` = 0)
or a ring of width w whose *outer* edge is that circle (drawn over R − w … R;
the extractor fills the ring, so the measured region is the disc the circle
bounds).  Extractor ``circle`` (:mod:`.extraction`: image and spherical
moments of the region); families :data:`.families.CIRCLE_FAMILIES`.
"""

from __future__ import annotations

import numpy as np

from . import view
from .config import CircleExtractionConfig, CircleTargetConfig
from .extraction import CircleExtractionStage, lost_region
from .families import CIRCLE_FAMILIES, CircleControlFamily
from ..base.kind import TargetKind
from ..base.target import Target
from ...features.circles import Circle3D as CircleGeometry
from ...params import ParameterError
from ...sim.scene import Circle3D


__all__ = ['CIRCLE_FAMILIES', 'CircleControlFamily', 'CircleExtractionStage', 'KIND']


def build_target(kind: str, t: CircleTargetConfig) -> Target:
    """Return a filled disc (``target.width`` = 0) or a ring whose outer edge has radius R."""
    R = float(t.radius)
    centre = np.asarray(t.center, dtype=float)
    normal = np.asarray(t.normal, dtype=float)
    w = float(t.width)
    if centre.shape != (3,) or not np.isfinite(centre).all():
        raise ParameterError(f'target.center needs 3 finite values, got {centre.tolist()}')
    if normal.shape != (3,) or not np.isfinite(normal).all() or not np.linalg.norm(normal) > 0:
        raise ParameterError(f'target.normal needs 3 finite values, not all 0, got '
                             f'{normal.tolist()}')
    if not (np.isfinite(w) and 0.0 <= w < R):
        raise ParameterError(f'target.width must be in [0, target.radius) = [0, {R}) '
                             f'(0 = a filled disc), got {w}')
    if w == 0.0:
        scene = Circle3D(centre, normal, R, filled=True)
    else:
        scene = Circle3D(centre, normal, R - w / 2.0, width=w)
    return Target('circle', 'circle', scene, radius=R, circle=CircleGeometry(centre, normal, R))


def make_region_extraction(e: CircleExtractionConfig, target: Target, camera, cTo_desired,
                           stage=CircleExtractionStage, what: str = 'circle'):
    """Return a planar-region extractor (a cut circle: lost, or its rim refined with 'edges')."""
    allowed = ('lost', 'edges') if stage is CircleExtractionStage else ('lost',)
    if e.sphere_truncated not in allowed:
        raise ValueError(f'the {target.kind} extractor reports a cut {what} lost'
                         + (" or refines its rim: sphere.truncated must be 'lost' or 'edges'"
                            if len(allowed) == 2 else ": sphere.truncated must be 'lost'"))
    if stage is CircleExtractionStage:
        return stage(camera, threshold=e.dots_threshold, min_area=e.sphere_min_area,
                     truncated=e.sphere_truncated)
    return stage(camera, threshold=e.dots_threshold, min_area=e.sphere_min_area)


def configure_extraction(stage: CircleExtractionStage, e: CircleExtractionConfig) -> None:
    """Apply the live-changeable ``feature_extractor`` parameters."""
    if type(stage) is CircleExtractionStage:
        stage.configure(threshold=e.dots_threshold, min_area=e.sphere_min_area,
                        truncated=e.sphere_truncated)
    else:
        stage.configure(threshold=e.dots_threshold, min_area=e.sphere_min_area)


def lost_measurement(target: Target):
    """Return the region's moments lost (NaN, quality 0)."""
    return lost_region()


def target_distance(target: Target, cTo: np.ndarray) -> float:
    """Return the camera's distance to the circle's plane."""
    c = target.circle_in_camera(cTo)
    return float(abs(c.normal @ c.centre))


KIND = TargetKind('circle', ('circle',), build_target, (CircleControlFamily,), 'circle',
                  make_region_extraction, configure_extraction, lost_measurement,
                  target_distance,
                  outline=view.outline, markers=view.markers,
                  target_config=CircleTargetConfig, extraction_config=CircleExtractionConfig)
