"""
Line targets: their ``target.*`` and extractor parameters, and typed parts.

The specs are declared here once; :data:`TARGET_PARAMS` and
:data:`EXTRACTION_PARAMS` are what the kind adds to the scenario schema
(composed in :mod:`vs_ros.core.scenarios.schema`), and
:class:`LineTargetConfig` /
:class:`LineExtractionConfig` the kind's own typed parts.
"""

from __future__ import annotations

from ..base.config import extraction_config, target_config
from ..points.config import DOTS_THRESHOLD, TRACKER_MAX_JUMP_PX
from ...params import ParamSpec

#: default ``target.lines``: the sides of a 0.4 m × 0.3 m rectangle in z = 0, anticlockwise
RECTANGLE_LINES = (0.0, -0.15, 0.0, 1.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 1.0, 0.0,
                   0.0, 0.15, 0.0, -1.0, 0.0, 0.0, -0.2, 0.0, 0.0, 0.0, -1.0, 0.0)

LINES = ParamSpec(
    'target.lines', list(RECTANGLE_LINES), 'lines: 3D lines in the object frame, '
    'flat [px, py, pz, ux, uy, uz, …] (a point and a direction per line, m); the '
    'default is the sides of a 0.4 m × 0.3 m rectangle')
LINE_LENGTH = ParamSpec(
    'target.line_length', 0.24, 'lines: drawn length of each line, centred on its '
    'point (m)', min=0.0, min_exclusive=True)
LINE_WIDTH = ParamSpec(
    'target.line_width', 0.01, 'lines: drawn width (diameter) of each line (m)',
    min=0.0, min_exclusive=True)
LINES_MIN_AREA = ParamSpec(
    'lines.min_area', 30, 'smallest line blob kept (px)', min=1, dynamic=True)
LINES_MAX_WIDTH_RATIO = ParamSpec(
    'lines.max_width_ratio', 0.2, 'a blob whose RMS width across its fitted great '
    'circle exceeds this fraction of its RMS length is not one line (lost)',
    min=0.0, min_exclusive=True, max=1.0, dynamic=True)
LINES_REFINE = ParamSpec(
    'lines.refine', 'blobs', "lines: the blobs' great circles (any camera), or "
    'refined from sub-pixel ridge points along each predicted line, clutter and '
    'occluders rejected (edges: perspective cameras; docs/EDGE_FITS.md)',
    choices=('blobs', 'edges'), dynamic=True)

#: the ``target.*`` specs the kind reads (declared here or by the kind it builds on)
TARGET_PARAMS = (LINES, LINE_LENGTH, LINE_WIDTH)
#: the extractor settings the kind reads
EXTRACTION_PARAMS = (DOTS_THRESHOLD, TRACKER_MAX_JUMP_PX, LINES_MIN_AREA, LINES_MAX_WIDTH_RATIO,
                     LINES_REFINE)

LineTargetConfig = target_config('LineTargetConfig', ('lines',), TARGET_PARAMS, __name__)
LineExtractionConfig = extraction_config('LineExtractionConfig', EXTRACTION_PARAMS, __name__)
