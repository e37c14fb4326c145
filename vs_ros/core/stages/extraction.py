"""
Stage 1: image → measurements (what the ``feature_extractor`` node wraps).

The extractor is the target kind's (:data:`vs_ros.core.kinds.KINDS`): dots
for point targets, ellipse moments for spheres, moments and marks for
marked spheres, region moments for circles and polygons, two image points
per line for lines.  This module resolves ``extractor: auto``, builds and
reconfigures the kind's stage, and gives its all-lost measurement.  The
settings are the typed :class:`~vs_ros.core.scenarios.typed.ExtractionConfig`
(a ``feature_extractor`` parameter mapping is parsed into one here, at the
boundary).
"""

from __future__ import annotations

from typing import Any, Mapping

from ..kinds import KINDS, Target
from ..scenarios.typed import ExtractionConfig
from ..vision.measurement import Measurement


def extractor_kind(name: str, target_kind: str) -> str:
    """Resolve ``extractor: auto`` from the target kind; check an explicit choice fits."""
    wanted = KINDS[target_kind].extractor
    if name == 'auto':
        return wanted
    if name != wanted:
        raise ValueError(f'extractor {name!r} does not fit a {target_kind} target '
                         f'(use {wanted!r} or auto)')
    return name


def make_extraction(settings: ExtractionConfig | Mapping[str, Any], target: Target, camera,
                    cTo_desired):
    """Build the target's extraction stage (``settings``: the typed stage-1 part)."""
    e = ExtractionConfig.parse(settings)
    extractor_kind(e.extractor, target.kind)
    return KINDS[target.kind].make_extraction(e, target, camera, cTo_desired)


def configure_extraction(stage, target: Target,
                         settings: ExtractionConfig | Mapping[str, Any]) -> None:
    """Apply the live-changeable settings to the target's stage."""
    KINDS[target.kind].configure_extraction(stage, ExtractionConfig.parse(settings))


def lost_measurement(target: Target) -> Measurement:
    """All-lost measurement of the target's extractor (no image, no camera_info)."""
    return KINDS[target.kind].lost_measurement(target)
