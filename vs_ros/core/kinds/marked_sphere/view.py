"""
What a marked sphere looks like to the user: its goal on the overlay, its RViz markers.

``outline``: the sphere's silhouette and centre plus its marks (labels
``mark{i}``, as the extractor's); ``markers``: the sphere and its marks.
"""

from __future__ import annotations

import numpy as np

from ...sim.markers import MARK_RGBA, MarkerSpec, sphere_marker
from ...vision.overlay import Shapes
from ...vision.target_outline import project_where_seen, sphere_outline


def outline(target, camera, cTo: np.ndarray) -> Shapes:
    """Return the sphere's silhouette, centre and marks imaged at ``cTo``."""
    marks = project_where_seen(camera, target.camera_points(cTo))
    return (sphere_outline(camera, *target.sphere_in_camera(cTo))
            + Shapes(marks, tuple(f'mark{i}' for i in range(len(marks)))))


def markers(target) -> list[MarkerSpec]:
    """Return the sphere (SPHERE at its centre) and its marks (SPHERE_LIST)."""
    s = target.scene_object
    d = 2.0 * float(s.mark_radius)
    return [sphere_marker(s.sphere.center_o, s.radius),
            MarkerSpec('SPHERE_LIST', 'target', 1, np.eye(4), (d, d, d), MARK_RGBA, s.marks_o)]
