"""
What a polygon target looks like to the user: its goal on the overlay, its RViz markers.

``outline``: the boundary sampled in 3D and projected; ``markers``: the
filled polygon (TRIANGLE_LIST, ear-clipped: non-convex polygons too) and its
boundary (LINE_STRIP), in the target frame.
"""

from __future__ import annotations

import numpy as np

from ...sim.markers import MarkerSpec, OUTLINE_WIDTH, TARGET_RGBA, triangulate
from ...vision.overlay import Shapes
from ...vision.target_outline import project_where_seen, segment_samples


def outline(target, camera, cTo: np.ndarray) -> Shapes:
    """Return the polygon's boundary imaged at ``cTo``."""
    V = target.polygon_in_camera(cTo)
    edges = [segment_samples(V[i], V[(i + 1) % len(V)])[:-1] for i in range(len(V))]
    uv = project_where_seen(camera, np.concatenate(edges))
    return Shapes(curves=[uv], curve_closed=[True], curve_labels=['polygon'])


def markers(target) -> list[MarkerSpec]:
    """Return the filled polygon and its boundary."""
    V = np.asarray(target.polygon, dtype=float)
    tris = V[triangulate(V)].reshape(-1, 3)
    return [MarkerSpec('TRIANGLE_LIST', 'target', 0, np.eye(4), (1.0, 1.0, 1.0), TARGET_RGBA,
                       tris),
            MarkerSpec('LINE_STRIP', 'target', 1, np.eye(4), (OUTLINE_WIDTH, 1.0, 1.0),
                       (0.5, 0.5, 0.5, 1.0), np.vstack([V, V[:1]]))]
