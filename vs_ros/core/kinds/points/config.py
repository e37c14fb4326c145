"""
Point targets: their ``target.*`` and extractor parameters, and typed parts.

The specs are declared here once; :data:`TARGET_PARAMS` and
:data:`EXTRACTION_PARAMS` are what the kind adds to the scenario schema
(composed in :mod:`vs_ros.core.scenarios.schema`), and
:class:`PointTargetConfig` /
:class:`PointExtractionConfig` the kind's own typed parts.
"""

from __future__ import annotations

from ..base.config import extraction_config, target_config
from ...params import ParamSpec

#: the ``target.type`` values of the kind
POINT_TYPES = ('square', 'points', 'cs', 'ca', 'ns', 'na')

SIDE = ParamSpec(
    'target.side', 1.0, 'side of the square target (m)', min=0.0, min_exclusive=True)
POINTS = ParamSpec(
    'target.points', [0.0], 'custom target points in the object frame, flat '
    '[x0, y0, z0, x1, …] (m); used when target.type = points')
DOTS_THRESHOLD = ParamSpec(
    'dots.threshold', -1.0, 'binarisation threshold (grey level); -1 = Otsu',
    min=-1.0, max=65535.0, dynamic=True)
DOTS_MIN_AREA = ParamSpec(
    'dots.min_area', 6, 'smallest blob kept (px)', min=1, dynamic=True)
DOTS_DETECTOR = ParamSpec(
    'dots.detector', 'local', 'local: each dot found by its contrast to its surroundings '
    'and measured between its own dark and bright levels (real light, docs/DOTS.md); '
    'global: one threshold (dots.threshold) for the frame',
    choices=('local', 'global'), dynamic=True)
DOTS_POLARITY = ParamSpec(
    'dots.polarity', 'bright', 'bright dots on a dark backing, or dark dots on a bright one',
    choices=('bright', 'dark'), dynamic=True)
DOTS_MIN_CONTRAST = ParamSpec(
    'dots.min_contrast', 20.0, 'local detector: least contrast of a dot to its surroundings '
    '(grey levels on a 0..255 scale)', min=0.0, min_exclusive=True, max=255.0, dynamic=True)
DOTS_ROI = ParamSpec(
    'dots.roi', [0.0, 0.0, 0.0, 0.0], 'optional hint: [u0, v0, u1, v1] (px), look for the '
    'dots only there; all zero (u1 <= u0) = the whole image', type='float[]', length=4,
    dynamic=True)
DOTS_MAX_AREA = ParamSpec(
    'dots.max_area', 0, 'largest blob kept (px), 0 = no limit', min=0, dynamic=True)
TRACKER_INITIAL = ParamSpec(
    'tracker.initial', 'marked', 'first assignment of blobs to target points: '
    'marked (largest blob is point 0, then the desired angular order), nearest '
    'desired projection, given order, or best rigid (similarity) fit; marked and model '
    'first pick the target among other blobs by its layout (model: identities from the '
    'layout only, docs/DOTS.md)',
    choices=('marked', 'model', 'nearest', 'order', 'rigid'))
TRACKER_MAX_JUMP_PX = ParamSpec(
    'tracker.max_jump_px', 40.0, 'largest motion of a dot between frames after '
    'prediction (px)', min=0.0, min_exclusive=True, dynamic=True)
TRACKER_COMMAND_DT = ParamSpec(
    'tracker.command_dt', 0.0, "centre each dot's gate on its position predicted "
    "from the controller's last command on cmd_twist held for this long (s; lockstep "
    'sim: its dt); -1 = the interval between image stamps; 0 = no prediction, the '
    'constant-velocity guess (docs/LARGE_ROTATION.md)', min=-1.0, dynamic=True)

#: the ``target.*`` specs the kind reads (declared here or by the kind it builds on)
TARGET_PARAMS = (SIDE, POINTS)
#: the extractor settings the kind reads
EXTRACTION_PARAMS = (DOTS_THRESHOLD, DOTS_MIN_AREA, DOTS_MAX_AREA, DOTS_DETECTOR,
                     DOTS_POLARITY, DOTS_MIN_CONTRAST, DOTS_ROI, TRACKER_INITIAL,
                     TRACKER_MAX_JUMP_PX, TRACKER_COMMAND_DT)

PointTargetConfig = target_config('PointTargetConfig', POINT_TYPES, TARGET_PARAMS, __name__)
PointExtractionConfig = extraction_config('PointExtractionConfig', EXTRACTION_PARAMS, __name__)
