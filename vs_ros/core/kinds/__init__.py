"""
Target kinds: one package per kind, registered in one table, :data:`KINDS`.

Each kind package (``points``, ``sphere``, ``marked_sphere``, ``circle``,
``lines``, ``polygon``) holds its target model builder, its extractor
binding (stage 1), its all-lost measurement and its control families
(stage 2), and exports one :class:`~.kind.TargetKind` as ``KIND``.  Everything
that dispatches on a kind — the scenario schema's choices, the extraction
stage, the feature stage, the closed loop — looks it up here.

Adding a kind: write ``kinds/<name>/`` with its ``KIND`` and its parameters
(``config.py``: its ``target.*`` and extractor specs and typed parts), add it
to :data:`KINDS` below, and add tests (docs/ARCHITECTURE.md); the scenario
schema composes the kind's parameters by itself.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from . import circle, lines, marked_sphere, points, polygon, sphere, tags, texture
from .base.family import ControlFamily, DEPTH_SOURCES
from .base.kind import TargetKind
from .base.target import Target
from ..params import ParameterError, ParamSpec
from ..parts import ConfigPart

#: THE table of target kinds, in the order of the schema's choices
KINDS: dict[str, TargetKind] = {k.name: k for k in (
    points.KIND, sphere.KIND, marked_sphere.KIND, circle.KIND, lines.KIND, polygon.KIND,
    tags.KIND, texture.KIND)}

#: every ``target.type`` value, kind by kind
TARGET_TYPES: tuple[str, ...] = tuple(t for k in KINDS.values() for t in k.types)
#: every control family name, kind by kind
FAMILIES: tuple[str, ...] = tuple(f for k in KINDS.values() for f in k.families)
#: the families that need a perspective camera
PERSPECTIVE_ONLY: tuple[str, ...] = tuple(f for k in KINDS.values() for f in k.perspective_only)
#: the families whose value is the normalised image points ``x0, y0, x1, y1, …``
IMAGE_POINT_FAMILIES: tuple[str, ...] = tuple(f for k in KINDS.values()
                                              for f in k.image_point_families)
#: every extractor name (``extractor`` parameter, besides ``auto``)
EXTRACTORS: tuple[str, ...] = tuple(dict.fromkeys(k.extractor for k in KINDS.values()))

#: the ``target.type`` parameter: its choices are the kinds' types
TARGET_TYPE = ParamSpec('target.type', TARGET_TYPES[0], "target model: the paper's planar square "
                        'of 4 points, custom points, the thesis Table 3.1 sets (cs, ca, ns, '
                        'na), a sphere, a marked sphere (thesis §3.4), a 3D circle (thesis '
                        '§2.5), 3D lines (§2.2), a planar polygon region (§2.4), one '
                        'AprilTag/ArUco tag or a board of tags (their corners are the points, '
                        'docs/TAGS.md), or a textured plane (photometric servoing, '
                        'docs/PHOTOMETRIC_PBVS.md)', choices=TARGET_TYPES)

_TARGET_SPECS = {s.name: s for k in KINDS.values() for s in k.target_params}
_KIND_OF_TYPE = {t: k for k in KINDS.values() for t in k.types}
_KIND_OF_FAMILY = {f: k for k in KINDS.values() for f in k.families}
_KIND_OF_EXTRACTOR = {k.extractor: k for k in KINDS.values()}

__all__ = ['ControlFamily', 'DEPTH_SOURCES', 'EXTRACTORS', 'FAMILIES', 'family_kind',
           'IMAGE_POINT_FAMILIES', 'KINDS', 'kind_of_extractor', 'kind_of_type', 'make_family',
           'make_target',
           'PERSPECTIVE_ONLY', 'Target', 'TARGET_TYPE', 'TARGET_TYPES', 'target_markers',
           'target_shapes', 'TargetKind']


def kind_of_type(target_type: str) -> TargetKind:
    """Return the kind of a ``target.type`` value (ParameterError if unknown)."""
    try:
        return _KIND_OF_TYPE[target_type]
    except KeyError:
        raise ParameterError(f'unknown target.type {target_type!r}; expected one of '
                             f'{TARGET_TYPES}') from None


def family_kind(name: str) -> TargetKind:
    """Return the kind of control family ``name`` (ValueError if unknown)."""
    try:
        return _KIND_OF_FAMILY[name]
    except KeyError:
        raise ValueError(f'unknown feature family {name!r}; expected one of '
                         f'{FAMILIES}') from None


def kind_of_extractor(name: str) -> TargetKind:
    """Return the kind whose extractor is ``name`` (ValueError if unknown)."""
    try:
        return _KIND_OF_EXTRACTOR[name]
    except KeyError:
        raise ValueError(f'unknown extractor {name!r}; expected one of {EXTRACTORS}') from None


def make_target(target) -> Target:
    """
    Build the target of a typed target part (the scenario's ``TargetConfig`` or a kind's own).

    A parameter mapping (``{'target.type': …}``: a notebook, a test, a node's
    parameters) is parsed first into the kind's own part
    (``kinds/<kind>/config.py``), validated by the same specs as the schema's.
    """
    t = as_target_config(target)
    return kind_of_type(t.type).build_target(t.type, t)


def as_target_config(target):
    """Return ``target`` as a typed target part (a mapping of ``target.*`` is parsed)."""
    if isinstance(target, ConfigPart):
        return target
    if not isinstance(target, Mapping):
        raise TypeError(f'expected a TargetConfig or a parameter mapping, got '
                        f'{type(target).__name__}')
    kind = kind_of_type(TARGET_TYPE.validate(target.get('target.type', TARGET_TYPE.default)))
    for name, spec in _TARGET_SPECS.items():     # the other kinds' target.* are checked too
        if name in target:
            spec.validate(target[name])
    return kind.target_config.from_params(target)


def target_markers(target) -> list:
    """
    Return the RViz markers of a target model (``core.sim.markers.MarkerSpec``; world = target).

    The kind's own ``markers`` (``kinds/<kind>/view.py``, bound in its
    :class:`TargetKind`) builds them; ValueError when the kind has none.
    """
    kind = KINDS.get(target.kind)
    if kind is None or kind.markers is None:
        raise ValueError(f'no RViz markers for a {target.kind!r} target')
    return kind.markers(target)


def target_shapes(target, camera, cTo: np.ndarray):
    """
    Return the image of ``target`` at pose ``cTo`` (object in camera frame) as overlay shapes.

    The kind's own ``outline`` (``kinds/<kind>/view.py``, bound in its
    :class:`TargetKind`) does the work; ValueError when the pose is not finite
    or the kind has none.
    """
    cTo = np.asarray(cTo, dtype=float)
    if cTo.shape != (4, 4) or not np.isfinite(cTo).all():
        raise ValueError(f'cTo must be a finite 4x4 pose, got shape {cTo.shape}')
    kind = KINDS.get(target.kind)
    if kind is None or kind.outline is None:
        raise ValueError(f'no outline for a {target.kind!r} target')
    return kind.outline(target, camera, cTo)


def make_family(name: str, target: Target, **options) -> ControlFamily:
    """Build the control family ``name`` for ``target`` (see :data:`FAMILIES`)."""
    return family_kind(name).family_class(name)(name, target, **options)
