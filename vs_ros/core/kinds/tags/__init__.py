"""
Fiducial tag targets (AprilTag, ArUco): one tag, or a board of tags on a plane.

Target types (kind ``tags``):

* ``tag`` — one tag of id ``target.tag_id`` and side ``target.tag_side``
  (the outer edge of its black border) centred at the origin of the plane
  ``z = 0``; its 4 outer corners are the 4 points, in the tag's own order
  (printed TL, TR, BR, BL), so no mark is needed and a 180° roll is
  unambiguous;
* ``tag_board`` — several tags at known places on the plane,
  ``target.tags = [id, x, y, side, angle, …]`` (5 values per tag, m and rad):
  every corner is a point; when some tags are hidden the visible ones still
  give features (:mod:`.families`).

Both from dictionary ``target.tag_dictionary`` (``apriltag_36h11`` …),
rendered by the simulator as the real bitmaps with a ``target.tag_margin``
-cell white quiet zone (:class:`~vs_ros.core.sim.tag_scene.TagBoard`).
Extractor ``tags`` (:mod:`.extraction`); families :data:`.families.TAG_FAMILIES`.
"""

from __future__ import annotations

import numpy as np

from . import view
from .config import BOARD, TAG_TYPES, TagExtractionConfig, TagTargetConfig
from .extraction import detector_settings, TagExtractionStage
from .families import TAG_FAMILIES, TagPointFamily
from .pose_families import TAG_POSE_FAMILIES, TagPoseFamily
from ..base.kind import TargetKind
from ..base.target import Target
from ...params import ParameterError
from ...sim.tag_scene import TagBoard
from ...vision.measurement import Measurement


__all__ = ['BOARD', 'KIND', 'TAG_FAMILIES', 'TAG_POSE_FAMILIES', 'TAG_TYPES', 'TagExtractionStage',
           'TagPointFamily', 'TagPoseFamily', 'detector_settings', 'target_tag_ids']


def build_target(kind: str, t: TagTargetConfig) -> Target:
    """Return the tag or tag-board target of the ``target.*`` parameters."""
    name = t.tag_dictionary
    margin = int(t.tag_margin)
    try:
        if kind == 'tag':
            board = TagBoard.single(name, int(t.tag_id),
                                    float(t.tag_side), margin=margin)
        else:
            flat = np.asarray(t.tags, dtype=float)
            if flat.size < 5 or flat.size % 5 or not np.isfinite(flat).all():
                raise ParameterError('target.tags needs 5 finite values per tag '
                                     f'(id, x, y, side, angle), got {flat.size}')
            rows = flat.reshape(-1, 5)
            if np.any(rows[:, 0] != np.round(rows[:, 0])):
                raise ParameterError('target.tags: tag ids must be integers')
            board = TagBoard(name, [(int(r[0]), *r[1:]) for r in rows], margin=margin)
    except ValueError as exc:
        if isinstance(exc, ParameterError):
            raise
        raise ParameterError(f'target ({kind}): {exc}') from None
    return Target('tags', kind, board)


def target_tag_ids(t: TagTargetConfig) -> list[int]:
    """Return the tag ids of the ``target.*`` parameters, in target order."""
    if t.type == 'tag':
        return [int(t.tag_id)]
    flat = np.asarray(t.tags, dtype=float).reshape(-1, 5)
    return [int(i) for i in flat[:, 0]]


def make_extraction(e: TagExtractionConfig, target: Target, camera,
                    cTo_desired) -> TagExtractionStage:
    """Return the tag extractor of the target's dictionary and ids, refining through ``camera``."""
    board = target.scene_object
    return TagExtractionStage(board.dictionary_name, board.ids, camera, **detector_settings(e))


def configure_extraction(stage: TagExtractionStage, e: TagExtractionConfig) -> None:
    """Apply the live-changeable ``tags.*`` parameters."""
    stage.configure(**detector_settings(e))


def lost_measurement(target: Target) -> Measurement:
    """Return every corner lost (NaN, quality 0)."""
    n = target.n_points
    return Measurement.from_points(np.full((n, 2), np.nan), np.zeros(n, dtype=bool))


def target_distance(target: Target, cTo: np.ndarray) -> float:
    """Return the smallest depth of the corners."""
    return float(target.camera_points(cTo)[:, 2].min())


def in_view(target: Target, camera, cTo: np.ndarray) -> bool:
    """Return True when every corner is inside the image."""
    return bool(np.all(camera.visible(target.camera_points(cTo))))


KIND = TargetKind('tags', TAG_TYPES, build_target, (TagPointFamily, TagPoseFamily), 'tags',
                  make_extraction,
                  configure_extraction, lost_measurement, target_distance, in_view=in_view,
                  outline=view.outline, markers=view.markers,
                  target_config=TagTargetConfig, extraction_config=TagExtractionConfig)
