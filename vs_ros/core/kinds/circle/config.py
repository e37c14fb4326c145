"""
Circle targets: their ``target.*`` and extractor parameters, and typed parts.

The specs are declared here once; :data:`TARGET_PARAMS` and
:data:`EXTRACTION_PARAMS` are what the kind adds to the scenario schema
(composed in :mod:`vs_ros.core.scenarios.schema`), and
:class:`CircleTargetConfig` /
:class:`CircleExtractionConfig` the kind's own typed parts.
"""

from __future__ import annotations

from ..base.config import extraction_config, target_config
from ..points.config import DOTS_THRESHOLD
from ..sphere.config import RADIUS, SPHERE_MIN_AREA, SPHERE_TRUNCATED
from ...params import ParamSpec


CENTER = ParamSpec(
    'target.center', [0.0, 0.0, 0.0], 'circle: centre in the object frame (m)',
    length=3)
NORMAL = ParamSpec(
    'target.normal', [0.0, 0.0, 1.0], "circle: normal of the circle's plane in the "
    'object frame (normalised)', length=3)
WIDTH = ParamSpec(
    'target.width', 0.01, 'circle: width of the drawn ring inside its outer edge of '
    'radius R (m); 0 = a filled disc', min=0.0)

#: the ``target.*`` specs the kind reads (declared here or by the kind it builds on)
TARGET_PARAMS = (RADIUS, CENTER, NORMAL, WIDTH)
#: the extractor settings the kind reads
EXTRACTION_PARAMS = (DOTS_THRESHOLD, SPHERE_TRUNCATED, SPHERE_MIN_AREA)

CircleTargetConfig = target_config('CircleTargetConfig', ('circle',), TARGET_PARAMS, __name__)
CircleExtractionConfig = extraction_config('CircleExtractionConfig', EXTRACTION_PARAMS, __name__)
