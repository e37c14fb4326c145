"""
What a circle target looks like to the user: its goal on the overlay, its RViz markers.

``outline``: the circle sampled in 3D and projected (true in any central
camera) and its centre; ``markers``: a LINE_STRIP ring (the drawn ring: its
width, inside the outer edge R) and, for a filled disc, a TRIANGLE_LIST fan,
both in a frame at the circle's centre with z along its normal.
"""

from __future__ import annotations

import numpy as np

from ...sim.markers import frame_with_z, MarkerSpec, OUTLINE_WIDTH, ring_points, TARGET_RGBA
from ...vision.overlay import Shapes
from ...vision.target_outline import circle_samples, project_where_seen


def outline(target, camera, cTo: np.ndarray) -> Shapes:
    """Return the circle and its centre imaged at ``cTo``."""
    c = target.circle_in_camera(cTo)
    uv = project_where_seen(camera, circle_samples(c.centre, c.normal, c.radius))
    centre = project_where_seen(camera, c.centre[None])
    return Shapes(centre, ('circle',), [uv], [True], ['circle'])


def markers(target) -> list[MarkerSpec]:
    """Return the ring (and the disc when filled), posed at the circle."""
    c = target.circle
    scene = target.scene_object
    T = frame_with_z(c.centre, c.normal)
    w = float(scene.width) or OUTLINE_WIDTH
    out = [MarkerSpec('LINE_STRIP', 'target', 0, T, (w, 1.0, 1.0), TARGET_RGBA,
                      ring_points(c.radius - (w / 2 if scene.width else 0.0)))]
    if scene.filled:
        ring = ring_points(c.radius)
        tri = np.stack([np.zeros((len(ring) - 1, 3)), ring[:-1], ring[1:]], axis=1)
        out.append(MarkerSpec('TRIANGLE_LIST', 'target', 1, T, (1.0, 1.0, 1.0), TARGET_RGBA,
                              tri.reshape(-1, 3)))
    return out
