"""
A kind's parameters: its ``target.*`` and extraction specs as its own typed parts.

Each kind declares, next to its target model (``kinds/<kind>/config.py``),
the specs of its ``target.*`` parameters and of its extractor's settings,
and generates from them its typed parts (:func:`target_config`,
:func:`extraction_config`, :mod:`vs_ros.core.parts`).  The scenario schema
is composed from every registered kind's specs one layer above
(:mod:`vs_ros.core.scenarios.schema`); a kind imports nothing from there.
A spec used by several kinds (``target.radius``, ``dots.threshold``) is
declared once, by one kind, and imported by the others (the same object).
"""

from __future__ import annotations

from typing import Iterable

from ...params import ParamSpec
from ...parts import make_part


def target_config(cls_name: str, types: tuple[str, ...], specs: Iterable[ParamSpec],
                  module: str) -> type:
    """Return the kind's typed target part: ``type`` (one of ``types``) and its ``target.*``."""
    type_spec = ParamSpec('target.type', types[0], 'target model', choices=tuple(types))
    return make_part(cls_name, f'The {cls_name[:-len("TargetConfig")] or "kind"} target '
                     'model (its ``target.*`` parameters).', [type_spec] + list(specs),
                     'target.', module=module)


def extraction_config(cls_name: str, specs: Iterable[ParamSpec], module: str) -> type:
    """Return the kind's typed extraction part (its extractor's settings)."""
    return make_part(cls_name, "The kind's extractor settings.", specs, module=module)
