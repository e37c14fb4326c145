"""
Marked sphere targets: their ``target.*`` and extractor parameters, and typed parts.

The specs are declared here once; :data:`TARGET_PARAMS` and
:data:`EXTRACTION_PARAMS` are what the kind adds to the scenario schema
(composed in :mod:`vs_ros.core.scenarios.schema`), and
:class:`MarkedSphereTargetConfig` /
:class:`MarkedSphereExtractionConfig` the kind's own typed parts.
"""

from __future__ import annotations

from ..base.config import extraction_config, target_config
from ..points.config import DOTS_THRESHOLD, TRACKER_MAX_JUMP_PX
from ..sphere.config import RADIUS, SPHERE_MIN_AREA, SPHERE_TRUNCATED
from ...params import ParamSpec


MARK_DISTANCE = ParamSpec(
    'target.mark_distance', 0.0, 'CC sphere: |P1P3| along the tangent (m); 0 = R/2',
    min=0.0)
MARK_ANGLE = ParamSpec(
    'target.mark_angle', 0.7853981633974483, 'special sphere: angle β between the '
    'marks seen from the centre (rad)', min=0.0, min_exclusive=True,
    max=3.141592653589793)

#: the ``target.*`` specs the kind reads (declared here or by the kind it builds on)
TARGET_PARAMS = (RADIUS, MARK_DISTANCE, MARK_ANGLE)
#: the extractor settings the kind reads
EXTRACTION_PARAMS = (DOTS_THRESHOLD, SPHERE_TRUNCATED, SPHERE_MIN_AREA, TRACKER_MAX_JUMP_PX)

MarkedSphereTargetConfig = target_config(
    'MarkedSphereTargetConfig', ('cc_sphere', 'special_sphere'), TARGET_PARAMS, __name__)
MarkedSphereExtractionConfig = extraction_config(
    'MarkedSphereExtractionConfig', EXTRACTION_PARAMS, __name__)
