"""
Tag targets: their ``target.*`` and extractor parameters, and typed parts.

The specs are declared here once; :data:`TARGET_PARAMS` and
:data:`EXTRACTION_PARAMS` are what the kind adds to the scenario schema
(composed in :mod:`vs_ros.core.scenarios.schema`), and
:class:`TagTargetConfig` /
:class:`TagExtractionConfig` the kind's own typed parts.
"""

from __future__ import annotations

from ..base.config import extraction_config, target_config
from ...params import ParamSpec
from ...vision.tags import (BACKENDS as TAG_BACKENDS, DICTIONARIES as TAG_DICTIONARIES,
                            REFINEMENTS as TAG_REFINEMENTS)

#: the ``target.type`` values of the kind
TAG_TYPES = ('tag', 'tag_board')
#: default ``target.tags``: four 36h11 tags of 10 cm at the corners of a 30 cm square
#: (all floats: a ROS double array, the ids written 0.0, 1.0, …)
BOARD = (0.0, -0.15, -0.15, 0.1, 0.0, 1.0, 0.15, -0.15, 0.1, 0.0,
         2.0, 0.15, 0.15, 0.1, 0.0, 3.0, -0.15, 0.15, 0.1, 0.0)

TAG_DICTIONARY = ParamSpec(
    'target.tag_dictionary', 'apriltag_36h11', 'tag, tag_board: the AprilTag / '
    'ArUco dictionary (OpenCV predefined, lower case)',
    choices=tuple(TAG_DICTIONARIES))
TAG_ID = ParamSpec(
    'target.tag_id', 0, 'tag: the tag id', min=0, max=4095)
TAG_SIDE = ParamSpec(
    'target.tag_side', 0.2, "tag: side of the tag's outer black border (m), centred "
    'at the origin of the plane z = 0, printed face towards −z', min=0.0,
    min_exclusive=True)
TAGS = ParamSpec(
    'target.tags', list(BOARD), 'tag_board: the tags on the plane z = 0, flat '
    '[id, x, y, side, angle, …] (5 per tag: centre (m), border side (m), in-plane '
    'rotation (rad); a double array: ids written 0.0, 1.0, …); the default is four '
    '10 cm tags at the corners of a 30 cm square')
TAG_MARGIN = ParamSpec(
    'target.tag_margin', 1, 'tag, tag_board: white quiet zone drawn around each tag '
    '(cells)', min=1, max=8)
TAGS_REFINE = ParamSpec(
    'tags.refine', 'edges', 'tag corner refinement: edges (border edges fitted as '
    "great circles through the camera model, docs/TAGS.md), or OpenCV's subpix, "
    'apriltag, contour, none', choices=TAG_REFINEMENTS, dynamic=True)
TAGS_BACKEND = ParamSpec(
    'tags.backend', 'aruco', 'tag decoder: aruco (OpenCV) or apriltag3 (the '
    'optional pupil-apriltags package, 36h11/25h9/16h5 only; docs/TAGS.md)',
    choices=TAG_BACKENDS, dynamic=True)
TAGS_COMPLETE = ParamSpec(
    'tags.complete', True, "aruco backend: a second pass with OpenCV's default "
    'detector settings, so that no tag they find is missed (about 1.6x the '
    'detection time; docs/TAGS.md)', dynamic=True)
TAGS_ADAPTIVE_WIN = ParamSpec(
    'tags.adaptive_win', [3, 23, 10], 'tag detection: adaptive-threshold window '
    '[min, max, step] (px)', type='int[]', length=3, min=1, max=1001, dynamic=True)
TAGS_MIN_PERIMETER_RATE = ParamSpec(
    'tags.min_perimeter_rate', 0.03, 'smallest tag perimeter kept, as a fraction of '
    'the larger image side', min=0.0, min_exclusive=True, max=4.0, dynamic=True)
TAGS_MAX_PERIMETER_RATE = ParamSpec(
    'tags.max_perimeter_rate', 4.0, 'largest tag perimeter kept, as a fraction of '
    'the larger image side', min=0.0, min_exclusive=True, max=16.0, dynamic=True)
TAGS_ERROR_CORRECTION_RATE = ParamSpec(
    'tags.error_correction_rate', 0.6, "fraction of the dictionary's bit-error "
    'correction used when decoding', min=0.0, max=1.0, dynamic=True)
TAGS_EDGE_WINDOW = ParamSpec(
    'tags.edge_window', 0.0, 'edges refinement: half width of the edge search '
    '(px); 0 = a third of a cell', min=0.0, max=50.0, dynamic=True)
TAGS_MIN_MARKER_DISTANCE_RATE = ParamSpec(
    'tags.min_marker_distance_rate', -1.0, "OpenCV's minMarkerDistanceRate; -1 = "
    '0.01 with the edges refinement (large tags on a dark background), 0.125 '
    'otherwise', min=-1.0, max=1.0, dynamic=True)

#: the ``target.*`` specs the kind reads (declared here or by the kind it builds on)
TARGET_PARAMS = (TAG_DICTIONARY, TAG_ID, TAG_SIDE, TAGS, TAG_MARGIN)
#: the extractor settings the kind reads
EXTRACTION_PARAMS = (TAGS_REFINE, TAGS_BACKEND, TAGS_COMPLETE, TAGS_ADAPTIVE_WIN,
                     TAGS_MIN_PERIMETER_RATE,
                     TAGS_MAX_PERIMETER_RATE, TAGS_ERROR_CORRECTION_RATE,
                     TAGS_EDGE_WINDOW, TAGS_MIN_MARKER_DISTANCE_RATE)

TagTargetConfig = target_config('TagTargetConfig', TAG_TYPES, TARGET_PARAMS, __name__)
TagExtractionConfig = extraction_config('TagExtractionConfig', EXTRACTION_PARAMS, __name__)
