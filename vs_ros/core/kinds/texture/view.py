"""
What a textured target looks like to the user: its goal on the overlay, its RViz markers.

``outline``: the plane's border imaged at a pose (sampled edges, so they bend
through a fish-eye or catadioptric camera) and its corners (``c0 … c3``);
``markers``: the plane (TRIANGLE_LIST, the target's colour) and its border
(LINE_STRIP) in the target frame.  The texture itself is not sent to RViz.
"""

from __future__ import annotations

import numpy as np

from ...sim.markers import MarkerSpec, OUTLINE_WIDTH, TARGET_RGBA
from ...vision.overlay import Shapes
from ...vision.target_outline import project_where_seen, segment_samples

#: colour of the plane's border in RViz
BORDER_RGBA = (0.1, 0.1, 0.1, 1.0)


def outline(target, camera, cTo: np.ndarray) -> Shapes:
    """Return the plane's border and corners imaged at ``cTo`` (NaN where not imaged)."""
    C = target.scene_object.corners()
    P = C @ cTo[:3, :3].T + cTo[:3, 3]
    curve = project_where_seen(camera, np.concatenate(
        [segment_samples(P[i], P[(i + 1) % 4])[:-1] for i in range(4)]))
    return Shapes(project_where_seen(camera, P), ('c0', 'c1', 'c2', 'c3'), [curve], [True],
                  ['texture'])


def markers(target) -> list[MarkerSpec]:
    """Return the plane (TRIANGLE_LIST) and its border (LINE_STRIP), in the target frame."""
    C = target.scene_object.corners()
    return [MarkerSpec('TRIANGLE_LIST', 'target', 0, np.eye(4), (1.0, 1.0, 1.0), TARGET_RGBA,
                       C[[0, 1, 2, 0, 2, 3]]),
            MarkerSpec('LINE_STRIP', 'target', 1, np.eye(4), (OUTLINE_WIDTH, 1.0, 1.0),
                       BORDER_RGBA, np.vstack([C, C[:1]]))]
