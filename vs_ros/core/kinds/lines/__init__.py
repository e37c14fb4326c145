"""
Line targets (thesis §2.2): N straight lines, point + direction each (``target.lines``).

Drawn as capsules of ``target.line_length`` × ``target.line_width``; the
default is the four sides of a 0.4 m × 0.3 m rectangle whose drawn segments
do not touch (each line is its own image blob, and a rectangle is not
90°-symmetric).  Extractor ``lines`` (:mod:`.extraction`: two oriented image
points per line, stable identities); families :data:`.families.LINE_FAMILIES`.
"""

from __future__ import annotations

import numpy as np

from . import view
from .config import LineExtractionConfig, LineTargetConfig, RECTANGLE_LINES
from .extraction import LineExtractionStage, lines_measurement
from .families import LINE_FAMILIES, LineControlFamily
from ..base.kind import TargetKind
from ..base.target import Target
from ...features.lines import line_planes
from ...params import ParameterError
from ...sim.scene import Line3D, Scene


__all__ = ['KIND', 'LINE_FAMILIES', 'LineControlFamily', 'LineExtractionStage',
           'RECTANGLE_LINES']


def build_target(kind: str, t: LineTargetConfig) -> Target:
    """Return the :class:`Line3D` objects of ``target.lines`` (6 values per line)."""
    flat = np.asarray(t.lines, dtype=float)
    if flat.size < 6 or flat.size % 6 or not np.isfinite(flat).all():
        raise ParameterError('target.lines needs 6 finite values per line (point, direction), '
                             f'got {flat.size}')
    length, width = float(t.line_length), float(t.line_width)
    if not (length > 0 and width > 0):
        raise ParameterError('target.line_length and target.line_width must be > 0')
    try:
        scene = Scene([Line3D(v[:3], v[3:], length=length, width=width)
                       for v in flat.reshape(-1, 6)])
    except ValueError as exc:
        raise ParameterError(f'target.lines: {exc}') from None
    return Target('lines', kind, scene)


def make_extraction(e: LineExtractionConfig, target: Target, camera,
                    cTo_desired) -> LineExtractionStage:
    """Return the line extractor, its reference the desired image of the target's lines."""
    P = target.line_points(cTo_desired)
    if not np.all(camera.sees(P.reshape(-1, 3))):
        raise ValueError('the desired pose does not image every target line')
    ends = camera.project(P.reshape(-1, 3)).reshape(-1, 2, 2)
    normals = np.stack([line_planes(Pi)[0] for Pi in P])
    return LineExtractionStage(camera, ends, normals, threshold=e.dots_threshold,
                               min_area=e.lines_min_area,
                               max_width_ratio=e.lines_max_width_ratio,
                               max_jump_px=e.tracker_max_jump_px, refine=e.lines_refine)


def configure_extraction(stage: LineExtractionStage, e: LineExtractionConfig) -> None:
    """Apply the live-changeable ``feature_extractor`` parameters."""
    stage.configure(threshold=e.dots_threshold, min_area=e.lines_min_area,
                    max_width_ratio=e.lines_max_width_ratio,
                    max_jump_px=e.tracker_max_jump_px, refine=e.lines_refine)


def lost_measurement(target: Target):
    """Return every line lost (NaN, quality 0)."""
    n = target.n_lines
    return lines_measurement(np.full((n, 2, 2), np.nan), np.zeros(n, dtype=bool))


def target_distance(target: Target, cTo: np.ndarray) -> float:
    """Return the depth of the nearest end of a drawn line."""
    return float(target.line_points(cTo)[..., 2].min())


KIND = TargetKind('lines', ('lines',), build_target, (LineControlFamily,), 'lines',
                  make_extraction, configure_extraction, lost_measurement, target_distance,
                  outline=view.outline, markers=view.markers,
                  target_config=LineTargetConfig, extraction_config=LineExtractionConfig)
