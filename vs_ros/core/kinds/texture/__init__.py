"""
Textured planar targets (``target.type: texture``): photometric (direct) visual servoing.

An image or a built-in procedural texture (``target.texture``) on a plane of
``target.texture_size`` in ``z = 0`` (:class:`~vs_ros.core.sim.textured_plane.TexturedPlane`,
ViSP's layout), ray cast by the simulator through any camera model.  Extractor
``photometric`` (:mod:`.extraction`: the dense feature → its reduced system);
families ``luminance`` and ``luminance_spherical`` (:mod:`.families`: ViSP's
Levenberg–Marquardt step).  Relative texture paths are looked up from the
working directory, then from the source tree (the folder above the
``vs_ros`` package), so ``test/data/textures/Klimt.pgm`` (GPL-2 data, see its
MANIFEST) works in a checkout; ``procedural:blobs`` needs no file.
"""

from __future__ import annotations

import os

import numpy as np

from . import view
from .config import TEXTURE_TYPES, TextureExtractionConfig, TextureTargetConfig
from .extraction import lost_system, PhotometricExtractionStage
from .families import LuminanceFamily, TEXTURE_FAMILIES
from ..base.kind import TargetKind
from ..base.target import Target
from ...params import ParameterError
from ...sim.textured_plane import load_texture, TexturedPlane

__all__ = ['KIND', 'TEXTURE_FAMILIES', 'LuminanceFamily', 'PhotometricExtractionStage',
           'SOURCE_TREE']

#: the folder above the vs_ros package (a source checkout's root)
SOURCE_TREE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))


def build_target(kind: str, t: TextureTargetConfig) -> Target:
    """Return the textured plane of ``target.texture`` and ``target.texture_size``."""
    spec = t.texture
    try:
        if not spec.startswith('procedural:') and not os.path.isabs(spec) \
                and not os.path.exists(spec):
            tex = load_texture(spec, SOURCE_TREE)
        else:
            tex = load_texture(spec)
        plane = TexturedPlane(tex, tuple(t.texture_size))
    except ValueError as exc:
        raise ParameterError(f'target (texture): {exc}') from None
    target = Target('texture', 'texture', plane)
    target.render_options = {'supersample': int(t.texture_supersample),
                             'background': float(t.texture_background)}
    return target


def make_extraction(e: TextureExtractionConfig, target: Target, camera,
                    cTo_desired) -> PhotometricExtractionStage:
    """Return the photometric extractor (its desired image rendered at ``cTo_desired``)."""
    return PhotometricExtractionStage(
        target.scene_object, camera, cTo_desired, feature=e.photometric_feature,
        depth=e.photometric_depth, border=e.photometric_border, law=e.photometric_law,
        **target.render_options)


def configure_extraction(stage: PhotometricExtractionStage,
                         e: TextureExtractionConfig) -> None:
    """Nothing of the photometric extractor changes live."""


def lost_measurement(target: Target):
    """Return the reduced system with every entry lost (the default feature's labels)."""
    return lost_system('luminance')


def target_distance(target: Target, cTo: np.ndarray) -> float:
    """Return the camera's distance to the plane z = 0 (signed: ≤ 0 when through it)."""
    centre = -cTo[:3, :3].T @ cTo[:3, 3]          # the camera centre in the object frame
    return float(-centre[2])                        # the camera looks at the plane from z < 0


def family_options(features, camera) -> dict:
    """Return the Levenberg–Marquardt schedule ``lm.mu``."""
    return {'mu': tuple(features.lm_mu)}


KIND = TargetKind('texture', TEXTURE_TYPES, build_target, (LuminanceFamily,), 'photometric',
                  make_extraction, configure_extraction, lost_measurement, target_distance,
                  family_options=family_options, outline=view.outline, markers=view.markers,
                  target_config=TextureTargetConfig,
                  extraction_config=TextureExtractionConfig)
