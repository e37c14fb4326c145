"""
What a tag target looks like to the user: its goal on the overlay, its RViz markers.

``outline``: each tag's border imaged at a pose — sampled edges, so they bend
correctly through a fish-eye or catadioptric camera — labelled with the tag's
id, and the corners (labels ``p{i}``, as the extractor's); ``markers``: each
tag's square (the tag plane) and its border outline in the target frame.
"""

from __future__ import annotations

import numpy as np

from ...sim.markers import MarkerSpec, OUTLINE_WIDTH, TARGET_RGBA
from ...vision.overlay import Shapes
from ...vision.target_outline import project_where_seen, segment_samples

#: colour of the tags' border outlines in RViz
BORDER_RGBA = (0.1, 0.1, 0.1, 1.0)


def outline(target, camera, cTo: np.ndarray) -> Shapes:
    """Return the tags' borders and corners imaged at ``cTo`` (NaN where not imaged)."""
    P = target.camera_points(cTo)
    curves = [project_where_seen(camera, np.concatenate(
        [segment_samples(Q[i], Q[(i + 1) % 4])[:-1] for i in range(4)]))
        for Q in P.reshape(-1, 4, 3)]
    ids = [str(i) for i in target.scene_object.ids]
    uv = project_where_seen(camera, P)
    return Shapes(uv, tuple(f'p{i}' for i in range(len(uv))), curves, [True] * len(curves), ids)


def markers(target) -> list[MarkerSpec]:
    """Return each tag's square (TRIANGLE_LIST) and border (LINE_STRIP), in the target frame."""
    out = []
    for k, t in enumerate(target.scene_object.tags):
        C = t.corners()
        out.append(MarkerSpec('TRIANGLE_LIST', 'target', 2 * k, np.eye(4), (1.0, 1.0, 1.0),
                              TARGET_RGBA, C[[0, 1, 2, 0, 2, 3]]))
        out.append(MarkerSpec('LINE_STRIP', 'target', 2 * k + 1, np.eye(4),
                              (OUTLINE_WIDTH, 1.0, 1.0), BORDER_RGBA, np.vstack([C, C[:1]])))
    return out
