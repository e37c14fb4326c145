"""
Point targets: the J⊕ paper's square, the thesis Table 3.1 sets, custom points.

Target types ``square`` (side ``target.side``), ``points`` (``target.points``,
3 values per point), ``cs``, ``ca``, ``ns``, ``na`` (thesis Table 3.1), all
rendered as dots; extractor ``dots`` (:mod:`.extraction`: detection, then
identity tracking); families :data:`.families.POINT_FAMILIES`.
"""

from __future__ import annotations

import numpy as np

from . import view
from .config import POINT_TYPES, PointExtractionConfig, PointTargetConfig
from .extraction import ExtractionStage
from .families import POINT_FAMILIES, PointControlFamily
from ..base.kind import TargetKind
from ..base.target import Target
from ...params import ParameterError
from ...sim.scene import PointSet
from ...vision.measurement import Measurement


__all__ = ['ExtractionStage', 'KIND', 'POINT_FAMILIES', 'POINT_TYPES', 'PointControlFamily']


def build_target(kind: str, t: PointTargetConfig) -> Target:
    """Return the point target of ``target.type`` = ``kind``."""
    if kind == 'square':
        return Target('points', kind, PointSet.square(t.side))
    if kind == 'points':
        flat = np.asarray(t.points, dtype=float)
        if flat.size < 3 or flat.size % 3:
            raise ParameterError(f'target.points needs 3 values per point, got {flat.size}')
        return Target('points', kind, PointSet(flat.reshape(-1, 3)))
    return Target('points', kind, PointSet.table_3_1(kind.upper()))


def make_extraction(e: PointExtractionConfig, target: Target, camera,
                    cTo_desired) -> ExtractionStage:
    """Return the dot extractor, its reference the desired image of the points."""
    ref = camera.project(target.camera_points(cTo_desired))
    if not np.isfinite(ref).all():
        raise ValueError('the desired pose does not image every target point')
    dist = np.linalg.norm(target.camera_points(cTo_desired), axis=1)
    return ExtractionStage(target.n_points, ref, e.tracker_initial,
                           threshold=e.dots_threshold, min_area=e.dots_min_area,
                           max_area=e.dots_max_area, max_jump_px=e.tracker_max_jump_px,
                           camera=camera, reference_distances=dist, planar=_planar(target),
                           **_detection(e))


def _planar(target: Target) -> bool:
    """Return True when the target's points lie in one plane (1e-9 of their spread)."""
    P = np.asarray(target.camera_points(np.eye(4)), dtype=float)
    if P.shape[0] < 4:
        return True
    s = np.linalg.svd(P - P.mean(axis=0), compute_uv=False)
    return bool(s[-1] <= 1e-9 * max(s[0], 1e-12))


def _detection(e: PointExtractionConfig) -> dict:
    """Return the dots detector's settings (``dots.detector``, ``dots.polarity``, …)."""
    r = [float(x) for x in e.dots_roi]
    roi = tuple(r) if len(r) == 4 and r[2] > r[0] and r[3] > r[1] else None
    return {'detector': e.dots_detector, 'polarity': e.dots_polarity,
            'min_contrast': e.dots_min_contrast, 'roi': roi}


def configure_extraction(stage: ExtractionStage, e: PointExtractionConfig) -> None:
    """Apply the live-changeable ``feature_extractor`` parameters."""
    stage.configure(threshold=e.dots_threshold, min_area=e.dots_min_area,
                    max_area=e.dots_max_area, max_jump_px=e.tracker_max_jump_px,
                    **_detection(e))


def lost_measurement(target: Target) -> Measurement:
    """Return every dot lost (NaN, quality 0)."""
    n = target.n_points
    return Measurement.from_points(np.full((n, 2), np.nan), np.zeros(n, dtype=bool))


def target_distance(target: Target, cTo: np.ndarray) -> float:
    """Return the smallest depth of the target's points."""
    return float(target.camera_points(cTo)[:, 2].min())


def family_options(f, camera) -> dict:
    """
    Return the point families' options: the mirror ξ (0 until the camera is known), pairs.

    ``f``: the typed features part (:class:`~vs_ros.core.scenarios.typed.FeaturesConfig`).
    """
    pr = f.point_cloud_pairs
    xi = (camera.xi or 0.0) if camera is not None else 0.0
    return {'xi': xi, 'cloud_pairs': ((pr[0], pr[1]), (pr[2], pr[3])),
            'cloud_frame': tuple(f.point_cloud_frame)}


def in_view(target: Target, camera, cTo: np.ndarray) -> bool:
    """Return True when every point is inside the image."""
    return bool(np.all(camera.visible(target.camera_points(cTo))))


KIND = TargetKind('points', POINT_TYPES, build_target, (PointControlFamily,), 'dots',
                  make_extraction, configure_extraction, lost_measurement, target_distance,
                  family_options, in_view,
                  outline=view.outline, markers=view.markers,
                  target_config=PointTargetConfig, extraction_config=PointExtractionConfig)
