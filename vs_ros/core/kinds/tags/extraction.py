"""
Stage 1 for tag targets: image → the tags' corners as point measurements (the ``tags`` extractor).

Detection and decoding by :class:`~vs_ros.core.vision.tags.TagDetector` on
the image as the camera gives it (distorted), corners refined through the
camera model of the CameraInfo; identities come from the tags' ids and the
corner order from the tags' own orientation, so no tracking or mark is
needed and a 180° roll is unambiguous.  The measurement holds the target's
points in its order — tag after tag, each tag's corners TL, TR, BR, BL —
as ``p{i}.u, p{i}.v`` pixels; the corners of a tag that is not decoded are
lost (NaN, quality 0).  The feature stage lifts them to the sphere through
the same camera model as dots.
"""

from __future__ import annotations


import numpy as np

from .config import TagExtractionConfig
from ...vision.measurement import Measurement
from ...vision.tags import REFINEMENTS, TagDetection, TagDetector


__all__ = ['TagExtractionStage', 'detector_settings', 'REFINEMENTS']


def detector_settings(e: TagExtractionConfig) -> dict:
    """Return the :class:`TagDetector` keyword settings of the typed ``tags.*`` settings."""
    rate = float(e.tags_min_marker_distance_rate)
    return {'refine': e.tags_refine, 'adaptive_win': tuple(e.tags_adaptive_win),
            'min_perimeter_rate': e.tags_min_perimeter_rate,
            'max_perimeter_rate': e.tags_max_perimeter_rate,
            'error_correction_rate': e.tags_error_correction_rate,
            'edge_window': e.tags_edge_window,
            'min_marker_distance_rate': None if rate < 0 else rate}


class TagExtractionStage:
    """Detect the target's tags; output their corners (4 per tag) as a :class:`Measurement`."""

    def __init__(self, dictionary_name: str, tag_ids, camera=None, **settings):
        """``tag_ids`` in target order; ``settings``: :class:`TagDetector` keywords."""
        self.tag_ids = tuple(int(i) for i in tag_ids)
        if not self.tag_ids:
            raise ValueError('a tag target needs at least one tag id')
        self.dictionary_name = dictionary_name
        self.camera = camera
        self.settings: dict = {}
        self.last: list[TagDetection] = []
        self.configure(**settings)

    def configure(self, **settings) -> None:
        """Rebuild the detector with new settings (all or nothing: ValueError keeps the old)."""
        merged = {**self.settings, **settings}
        self.detector = TagDetector(self.dictionary_name, ids=self.tag_ids, camera=self.camera,
                                    **merged)
        self.settings = merged

    def reset(self) -> None:
        """Nothing to forget: every frame is decoded on its own."""
        self.last = []

    def process(self, gray: np.ndarray) -> Measurement:
        """One grey frame → the corners of every target tag (lost where not decoded)."""
        self.last = self.detector.detect(gray)
        found = {d.id: d.corners for d in self.last}
        n = len(self.tag_ids)
        uv = np.full((n, 4, 2), np.nan)
        valid = np.zeros((n, 4), dtype=bool)
        for k, i in enumerate(self.tag_ids):
            if i in found:
                uv[k] = found[i]
                valid[k] = True
        return Measurement.from_points(uv.reshape(-1, 2), valid.reshape(-1))

    def tags_json(self) -> list[dict]:
        """Return the last frame's tags as ``[{"id", "corners"}]`` (the overlay's tag list)."""
        return [d.to_json() for d in self.last]
