"""
Target kinds: one package per kind, registered in one table, :data:`KINDS`.

Each kind package (``points``, ``sphere``, ``marked_sphere``, ``circle``,
``lines``, ``polygon``) holds its target model builder, its extractor
binding (stage 1), its all-lost measurement and its control families
(stage 2), and exports one :class:`~.kind.TargetKind` as ``KIND``.  Everything
that dispatches on a kind — the scenario schema's choices, the extraction
stage, the feature stage, the closed loop — looks it up here.

Adding a kind: write ``kinds/<name>/`` with its ``KIND``, add it to
:data:`KINDS` below, declare its ``target.*`` parameters in
:mod:`vs_ros.core.scenarios.schema`, and add tests (docs/ARCHITECTURE.md).
"""

from __future__ import annotations

from . import circle, lines, marked_sphere, points, polygon, sphere, tags
from .family import ControlFamily, DEPTH_SOURCES
from .kind import TargetKind
from .target import Target
from ..params import ParameterError

#: THE table of target kinds, in the order of the schema's choices
KINDS: dict[str, TargetKind] = {k.name: k for k in (
    points.KIND, sphere.KIND, marked_sphere.KIND, circle.KIND, lines.KIND, polygon.KIND,
    tags.KIND)}

#: every ``target.type`` value, kind by kind
TARGET_TYPES: tuple[str, ...] = tuple(t for k in KINDS.values() for t in k.types)
#: every control family name, kind by kind
FAMILIES: tuple[str, ...] = tuple(f for k in KINDS.values() for f in k.families)
#: the families that need a perspective camera
PERSPECTIVE_ONLY: tuple[str, ...] = tuple(f for k in KINDS.values() for f in k.perspective_only)
#: every extractor name (``extractor`` parameter, besides ``auto``)
EXTRACTORS: tuple[str, ...] = tuple(dict.fromkeys(k.extractor for k in KINDS.values()))

_KIND_OF_TYPE = {t: k for k in KINDS.values() for t in k.types}
_KIND_OF_FAMILY = {f: k for k in KINDS.values() for f in k.families}
_KIND_OF_EXTRACTOR = {k.extractor: k for k in KINDS.values()}

__all__ = ['ControlFamily', 'DEPTH_SOURCES', 'EXTRACTORS', 'FAMILIES', 'family_kind', 'KINDS',
           'kind_of_extractor', 'kind_of_type', 'make_family', 'make_target',
           'PERSPECTIVE_ONLY', 'Target', 'TARGET_TYPES', 'TargetKind']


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
    Build the target of a :class:`~vs_ros.core.scenarios.typed.TargetConfig`.

    A parameter mapping (``{'target.type': …}``: a notebook, a test, a node's
    parameters) is parsed into one first, validated by the schema: the kinds
    only ever see the typed part.
    """
    t = as_target_config(target)
    return kind_of_type(t.type).build_target(t.type, t)


def as_target_config(target):
    """Return ``target`` as a TargetConfig (a mapping of ``target.*`` parameters is parsed)."""
    from ..scenarios.typed import TargetConfig     # the schema imports this package
    return TargetConfig.parse(target)


def make_family(name: str, target: Target, **options) -> ControlFamily:
    """Build the control family ``name`` for ``target`` (see :data:`FAMILIES`)."""
    return family_kind(name).family_class(name)(name, target, **options)
