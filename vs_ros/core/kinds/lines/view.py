"""
What a line target looks like to the user: its goal on the overlay, its RViz markers.

``outline``: each drawn segment sampled in 3D and projected (it bends in a
fish-eye or catadioptric image), labelled ``l{i}`` as the extractor's;
``markers``: the segments as one LINE_LIST of the drawn width.
"""

from __future__ import annotations

import numpy as np

from ...sim.markers import MarkerSpec, TARGET_RGBA
from ...vision.overlay import Shapes
from ...vision.target_outline import project_where_seen, segment_samples


def outline(target, camera, cTo: np.ndarray) -> Shapes:
    """Return the drawn segments imaged at ``cTo``."""
    curves = [project_where_seen(camera, segment_samples(P[0], P[1]))
              for P in target.line_points(cTo)]
    return Shapes(curves=curves, curve_closed=[False] * len(curves),
                  curve_labels=[f'l{i}' for i in range(len(curves))])


def markers(target) -> list[MarkerSpec]:
    """Return the drawn segments (LINE_LIST) in the target frame."""
    ends = np.concatenate([line.endpoints_o for line in target.scene_object])
    w = float(next(iter(target.scene_object)).width)
    return [MarkerSpec('LINE_LIST', 'target', 0, np.eye(4), (w, 1.0, 1.0), TARGET_RGBA, ends)]
