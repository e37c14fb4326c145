"""
Polygon targets: their ``target.*`` and extractor parameters, and typed parts.

The specs are declared here once; :data:`TARGET_PARAMS` and
:data:`EXTRACTION_PARAMS` are what the kind adds to the scenario schema
(composed in :mod:`vs_ros.core.scenarios.schema`), and
:class:`PolygonTargetConfig` /
:class:`PolygonExtractionConfig` the kind's own typed parts.
"""

from __future__ import annotations

from ..base.config import extraction_config, target_config
from ...params import ParamSpec

#: default ``target.polygon``: an irregular non-convex pentagon in z = 0 (m), about 26 × 21 cm
PENTAGON = (-0.12, -0.08, 0.0, 0.10, -0.10, 0.0, 0.14, 0.06, 0.0, -0.02, 0.0, 0.0,
            -0.06, 0.11, 0.0)

POLYGON = ParamSpec(
    'target.polygon', list(PENTAGON), 'polygon: vertices of a filled planar polygon '
    'in the object frame, in boundary order, flat [x0, y0, z0, x1, …] (m); the '
    'default is an irregular non-convex pentagon in z = 0 (no symmetry: 6 DOF)')

#: the ``target.*`` specs the kind reads (declared here or by the kind it builds on)
TARGET_PARAMS = (POLYGON,)
#: the extractor settings the kind reads
EXTRACTION_PARAMS = ()

PolygonTargetConfig = target_config('PolygonTargetConfig', ('polygon',), TARGET_PARAMS, __name__)
PolygonExtractionConfig = extraction_config('PolygonExtractionConfig', EXTRACTION_PARAMS, __name__)
