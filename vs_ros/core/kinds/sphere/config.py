"""
Sphere targets: their ``target.*`` and extractor parameters, and typed parts.

The specs are declared here once; :data:`TARGET_PARAMS` and
:data:`EXTRACTION_PARAMS` are what the kind adds to the scenario schema
(composed in :mod:`vs_ros.core.scenarios.schema`), and
:class:`SphereTargetConfig` /
:class:`SphereExtractionConfig` the kind's own typed parts.
"""

from __future__ import annotations

from ..base.config import extraction_config, target_config
from ..points.config import DOTS_THRESHOLD
from ...params import ParamSpec


RADIUS = ParamSpec(
    'target.radius', 0.1, 'sphere or circle radius R (m)', min=0.0,
    min_exclusive=True)
SPHERE_TRUNCATED = ParamSpec(
    'sphere.truncated', 'lost', 'a sphere cut by the border or occluded: report it '
    'lost, fit an ellipse to the visible rim of its blob (fit), or refine the '
    "predicted ellipse from sub-pixel grey-level edge points, the occluder's and "
    "the border's rejected (edges; docs/EDGE_FITS.md); a 3D circle: lost or edges, a "
    'polygon: lost',
    choices=('lost', 'fit', 'edges'),
    dynamic=True)
SPHERE_MIN_AREA = ParamSpec(
    'sphere.min_area', 20, 'smallest sphere or circle image kept (px)', min=1,
    dynamic=True)

#: the ``target.*`` specs the kind reads (declared here or by the kind it builds on)
TARGET_PARAMS = (RADIUS,)
#: the extractor settings the kind reads
EXTRACTION_PARAMS = (DOTS_THRESHOLD, SPHERE_TRUNCATED, SPHERE_MIN_AREA)

SphereTargetConfig = target_config('SphereTargetConfig', ('sphere',), TARGET_PARAMS, __name__)
SphereExtractionConfig = extraction_config('SphereExtractionConfig', EXTRACTION_PARAMS, __name__)
