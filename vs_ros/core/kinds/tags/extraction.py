"""
Stage 1 for tag targets: image → the tags' corners as point measurements (the ``tags`` extractor).

Detection and decoding by :class:`~vs_ros.core.vision.tags.TagDetector` on
the image as the camera gives it (distorted), corners refined through the
camera model of the CameraInfo; identities come from the tags' ids and the
corner order from the tags' own orientation, so no tracking or mark is
needed and a 180° roll is unambiguous.  The measurement holds the target's
points in its order — tag after tag, each tag's corners TL, TR, BR, BL —
as ``p{i}.u, p{i}.v`` pixels; the corners of a tag that is not decoded are
lost (NaN, quality 0).  When the image holds several tags of a target id
the stage picks deterministically — the largest in the image (the nearest or
the most frontal, whose corners are the most accurate), ties broken by row
then column — and says so: those corners get quality :data:`REPEATED_QUALITY`
and :attr:`TagExtractionStage.status` names the id, the count and the pick.
Corners the edge refinement could not fit (the decoder's own) get
:data:`UNREFINED_QUALITY`.  The feature stage lifts them to the sphere through
the same camera model as dots.
"""

from __future__ import annotations


import numpy as np

from .config import TagExtractionConfig
from ...vision.measurement import Measurement
from ...vision.tags import REFINEMENTS, TagDetection, TagDetector


__all__ = ['REFINEMENTS', 'REPEATED_QUALITY', 'TagExtractionStage', 'UNREFINED_QUALITY',
           'detector_settings', 'pick']

#: quality of the corners of a target id seen more than once (valid, but flagged)
REPEATED_QUALITY = 0.5
#: quality of corners the edge refinement could not fit (the decoder's corners)
UNREFINED_QUALITY = 0.5


def pick(detections: list[TagDetection]) -> TagDetection:
    """Return the one of several detections of an id to use: the largest, then top, then left."""
    def key(d):
        c = d.corners.mean(axis=0)
        return (-round(d.area, 6), round(float(c[1]), 6), round(float(c[0]), 6))
    return min(detections, key=key)


def detector_settings(e: TagExtractionConfig) -> dict:
    """Return the :class:`TagDetector` keyword settings of the typed ``tags.*`` settings."""
    rate = float(e.tags_min_marker_distance_rate)
    return {'refine': e.tags_refine, 'adaptive_win': tuple(e.tags_adaptive_win),
            'min_perimeter_rate': e.tags_min_perimeter_rate,
            'max_perimeter_rate': e.tags_max_perimeter_rate,
            'error_correction_rate': e.tags_error_correction_rate,
            'edge_window': e.tags_edge_window,
            'min_marker_distance_rate': None if rate < 0 else rate,
            'backend': e.tags_backend, 'complete': bool(e.tags_complete)}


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
        #: per target tag: 'ok', 'missing', 'unrefined' or 'repeated: …' (the last frame)
        self.status: dict[int, str] = {}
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
        self.status = {}

    def process(self, gray: np.ndarray) -> Measurement:
        """One grey frame → the corners of every target tag (lost where not decoded)."""
        self.last = self.detector.detect(gray)
        found: dict[int, list[TagDetection]] = {}
        for d in self.last:
            found.setdefault(d.id, []).append(d)
        n = len(self.tag_ids)
        uv = np.full((n, 4, 2), np.nan)
        q = np.zeros((n, 4))
        status = {}
        for k, i in enumerate(self.tag_ids):
            if i not in found:
                status[i] = 'missing'
                continue
            d = pick(found[i])
            uv[k] = d.corners
            q[k] = 1.0
            status[i] = 'ok'
            if not d.refined:
                q[k] = UNREFINED_QUALITY
                status[i] = 'unrefined'
            if d.repeated:
                q[k] = min(q[k, 0], REPEATED_QUALITY)
                c = d.corners.mean(axis=0)
                status[i] = (f'repeated: {d.count} tags of id {i} in view, kept the largest '
                             f'(centre {c[0]:.1f}, {c[1]:.1f})')
        self.status = status
        m = Measurement.from_points(uv.reshape(-1, 2), np.isfinite(uv[..., 0]).reshape(-1))
        return Measurement(m.labels, m.values, np.repeat(q.reshape(-1), 2))

    def tags_json(self) -> list[dict]:
        """Return the last frame's tags as ``[{"id", "corners"}]`` (the overlay's tag list)."""
        return [d.to_json() for d in self.last]
