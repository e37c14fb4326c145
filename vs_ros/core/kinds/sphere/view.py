"""
What a sphere target looks like to the user: its goal on the overlay, its RViz marker.

``outline``: the sphere's silhouette, the image of its rim circle (thesis
§2.3, :func:`~vs_ros.core.vision.target_outline.sphere_rim`), and its
centre; ``markers``: a SPHERE marker at the centre, scaled to the diameter.
"""

from __future__ import annotations

import numpy as np

from ...sim.markers import sphere_marker
from ...vision.target_outline import sphere_outline


def outline(target, camera, cTo: np.ndarray):
    """Return the sphere's silhouette and centre imaged at ``cTo``."""
    return sphere_outline(camera, *target.sphere_in_camera(cTo))


def markers(target) -> list:
    """Return the sphere (SPHERE at its centre)."""
    s = target.scene_object
    return [sphere_marker(s.center_o, s.radius)]
