"""
Planar-region targets (thesis §2.4): a filled planar polygon, vertices ``target.polygon``.

Vertices in the object frame in boundary order; the default is an irregular
non-convex pentagon in z = 0, with no symmetry, so that its moments fix all
six DOF (:mod:`vs_ros.core.features.planar_regions`).  Extractor ``polygon``
(:mod:`.extraction`: spherical and image moments of the region); families
:data:`.families.POLYGON_FAMILIES` (spherical moments in :mod:`.families`,
image moments in :mod:`.image_moment_families`).
"""

from __future__ import annotations

import numpy as np

from . import view
from .config import PENTAGON, PolygonExtractionConfig, PolygonTargetConfig
from .extraction import lost_polygon, PolygonExtractionStage
from .families import POLYGON_FAMILIES, PolygonControlFamily
from .image_moment_families import PolygonImageMomentFamily
from ..base.kind import TargetKind
from ..base.target import Target
from ..circle import configure_extraction, make_region_extraction
from ...features.planar_regions import polygon_plane
from ...params import ParameterError
from ...sim.scene import Polygon3D


__all__ = ['KIND', 'PENTAGON', 'POLYGON_FAMILIES', 'PolygonControlFamily',
           'PolygonExtractionStage', 'PolygonImageMomentFamily']


def build_target(kind: str, t: PolygonTargetConfig) -> Target:
    """Return the filled planar polygon of ``target.polygon`` (3 values per vertex)."""
    flat = np.asarray(t.polygon, dtype=float)
    if flat.size < 9 or flat.size % 3 or not np.isfinite(flat).all():
        raise ParameterError('target.polygon needs >= 3 vertices of 3 finite values each, '
                             f'got {flat.size} values')
    V = flat.reshape(-1, 3)
    try:
        scene = Polygon3D(V)
    except ValueError as exc:
        raise ParameterError(f'target.polygon: {exc}') from None
    return Target('polygon', 'polygon', scene, polygon=V)


def make_extraction(e: PolygonExtractionConfig, target: Target, camera,
                    cTo_desired) -> PolygonExtractionStage:
    """Return the polygon-region extractor."""
    return make_region_extraction(e, target, camera, cTo_desired, PolygonExtractionStage,
                                  'region')


def lost_measurement(target: Target):
    """Return the region's moments lost (NaN, quality 0)."""
    return lost_polygon()


def target_distance(target: Target, cTo: np.ndarray) -> float:
    """Return the camera's distance to the polygon's plane ``n·P = 1``."""
    return float(1.0 / np.linalg.norm(polygon_plane(target.polygon_in_camera(cTo))))


KIND = TargetKind('polygon', ('polygon',), build_target,
                  (PolygonControlFamily, PolygonImageMomentFamily), 'polygon', make_extraction,
                  configure_extraction, lost_measurement, target_distance,
                  outline=view.outline, markers=view.markers,
                  target_config=PolygonTargetConfig, extraction_config=PolygonExtractionConfig)
