"""
What a point target looks like to the user: its goal on the overlay, its RViz markers.

``outline``: the points projected at a pose (labels ``p{i}``, as the
extractor's); ``markers``: the points as spheres (point 0, the target's
mark, in the mark colour) and the polyline joining them.
"""

from __future__ import annotations

import numpy as np

from ...sim.markers import MARK_RGBA, MarkerSpec, OUTLINE_WIDTH, TARGET_RGBA
from ...vision.overlay import Shapes
from ...vision.target_outline import project_where_seen


def outline(target, camera, cTo: np.ndarray) -> Shapes:
    """Return the target's points imaged at ``cTo`` (NaN where not imaged)."""
    uv = project_where_seen(camera, target.camera_points(cTo))
    return Shapes(uv, tuple(f'p{i}' for i in range(len(uv))))


def markers(target) -> list[MarkerSpec]:
    """Return the points (SPHERE_LIST, point 0 marked) and their polyline, in the target frame."""
    P = target.points_o
    d = 2.0 * float(getattr(target.scene_object, 'radius', 0.02))
    colours = np.tile(TARGET_RGBA, (len(P), 1))
    colours[0] = MARK_RGBA
    return [MarkerSpec('SPHERE_LIST', 'target', 0, np.eye(4), (d, d, d), TARGET_RGBA, P,
                       colours),
            MarkerSpec('LINE_STRIP', 'target', 1, np.eye(4), (OUTLINE_WIDTH, 1.0, 1.0),
                       (0.7, 0.7, 0.7, 0.6), np.vstack([P, P[:1]]))]
