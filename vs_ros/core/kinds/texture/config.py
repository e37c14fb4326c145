"""
Texture targets: their ``target.*`` and extractor parameters, and typed parts.

The specs are declared here once; :data:`TARGET_PARAMS` and
:data:`EXTRACTION_PARAMS` are what the kind adds to the scenario schema
(composed in :mod:`vs_ros.core.scenarios.schema`), and
:class:`TextureTargetConfig` / :class:`TextureExtractionConfig` the kind's own
typed parts.
"""

from __future__ import annotations

from ..base.config import extraction_config, target_config
from ...params import ParamSpec

#: the ``target.type`` values of the kind
TEXTURE_TYPES = ('texture',)

TEXTURE = ParamSpec(
    'target.texture', 'procedural:blobs', 'texture: the image on the plane, a file (grey; a '
    'relative path is looked up from the working directory, then from the source tree, '
    'e.g. test/data/textures/Klimt.pgm) or a built-in procedural:blobs | '
    'procedural:waves[:seed]')
TEXTURE_SIZE = ParamSpec(
    'target.texture_size', [0.6, 0.43], 'texture: the plane (width, height) in m, centred '
    "at the origin of z = 0, texture column 0 at x = −w/2 (ViSP's layout)", length=2)
TEXTURE_SUPERSAMPLE = ParamSpec(
    'target.texture_supersample', 1, 'texture: samples per pixel and axis, each a bilinear '
    "texture read (1 = ViSP's vpImageSimulator)", min=1, max=8)
TEXTURE_BACKGROUND = ParamSpec(
    'target.texture_background', 0.0, 'texture: grey level off the plane', min=0.0,
    max=255.0)
PHOTOMETRIC_FEATURE = ParamSpec(
    'photometric.feature', 'luminance', 'texture target: the dense feature the extractor '
    "computes: luminance (ViSP's, image plane, perspective) or luminance_spherical (Caron "
    'et al. 2013, any camera); must match feature',
    choices=('luminance', 'luminance_spherical'))
PHOTOMETRIC_DEPTH = ParamSpec(
    'photometric.depth', 1.0, 'texture target: the constant depth Z (luminance) or distance '
    'ρ (luminance_spherical) in L (m)', min=0.0, min_exclusive=True)
PHOTOMETRIC_BORDER = ParamSpec(
    'photometric.border', 10, "texture target: pixels left out at the image's border "
    "(vpFeatureLuminance's 10)", min=3, max=1000)
PHOTOMETRIC_LAW = ParamSpec(
    'photometric.law', 'desired', 'texture target: the matrix M of the reduced system '
    "(MᵀM, Mᵀe) sent on: L* (ViSP's example), the current L or (L + L*)/2",
    choices=('desired', 'current', 'mean'))

#: the ``target.*`` specs the kind reads
TARGET_PARAMS = (TEXTURE, TEXTURE_SIZE, TEXTURE_SUPERSAMPLE, TEXTURE_BACKGROUND)
#: the extractor settings the kind reads
EXTRACTION_PARAMS = (PHOTOMETRIC_FEATURE, PHOTOMETRIC_DEPTH, PHOTOMETRIC_BORDER,
                     PHOTOMETRIC_LAW)

TextureTargetConfig = target_config('TextureTargetConfig', TEXTURE_TYPES, TARGET_PARAMS,
                                    __name__)
TextureExtractionConfig = extraction_config('TextureExtractionConfig', EXTRACTION_PARAMS,
                                            __name__)
