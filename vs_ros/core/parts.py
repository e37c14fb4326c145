"""
Typed config parts: small frozen dataclasses generated from :class:`~.params.ParamSpec` lists.

A part has one field per parameter (its default the spec's default); a
field is the parameter's name without the part's prefix, dots as
underscores (``tracker.max_jump_px`` → ``tracker_max_jump_px``,
``target.radius`` → ``radius`` with the prefix ``target.``).
``Part.from_params(values)`` is the one validation path: every value goes
through its spec's :meth:`~.params.ParamSpec.validate`, a missing one takes
the spec's default.  The kinds generate their own parts from the specs they
declare (``kinds/<kind>/config.py``); the scenario layer composes the whole
scenario's parts from every kind's (:mod:`vs_ros.core.scenarios.typed`).
"""

from __future__ import annotations

from dataclasses import make_dataclass
import keyword
from typing import Any, Iterable, Mapping

from .params import ParamSpec


class ConfigPart:
    """Common methods of the generated parts (``from_params``, ``to_params``, ``spec``)."""

    #: field name → parameter name
    PARAMS: dict[str, str] = {}
    #: parameter name → its declaration
    SPECS: dict[str, ParamSpec] = {}

    @classmethod
    def from_params(cls, values: Mapping[str, Any]):
        """Validate the part's parameters of ``values`` (missing ones: the defaults)."""
        kw = {}
        for f, name in cls.PARAMS.items():
            spec = cls.SPECS[name]
            kw[f] = _frozen(spec.validate(values[name]) if name in values else spec.default)
        return cls(**kw)

    @classmethod
    def parse(cls, value):
        """Return ``value`` if it is this part, else parse it (a parameter mapping) into one."""
        if isinstance(value, cls):
            return value
        if not isinstance(value, Mapping):
            raise TypeError(f'expected a {cls.__name__} or a parameter mapping, got '
                            f'{type(value).__name__}')
        return cls.from_params(value)

    def to_params(self) -> dict[str, Any]:
        """Return ``{parameter name: value}`` (lists for array parameters)."""
        return {name: _thawed(getattr(self, f)) for f, name in self.PARAMS.items()}

    def replace(self, **changes):
        """Return a copy with fields changed, validated like :meth:`from_params`."""
        p = self.to_params()
        for f, v in changes.items():
            if f not in self.PARAMS:
                raise TypeError(f'{type(self).__name__} has no field {f!r}')
            p[self.PARAMS[f]] = v
        return type(self).from_params(p)

    @classmethod
    def spec(cls, field_name: str) -> ParamSpec:
        """Return the declaration of a field."""
        return cls.SPECS[cls.PARAMS[field_name]]


def _frozen(v):
    return tuple(v) if isinstance(v, list) else v


def _thawed(v):
    return list(v) if isinstance(v, tuple) else v


def field_name(param: str, prefix: str = '', renames: Mapping[str, str] | None = None) -> str:
    """Return the field of parameter ``param`` in a part whose prefix is ``prefix``."""
    if renames and param in renames:
        return renames[param]
    name = param[len(prefix):] if prefix and param.startswith(prefix) else param
    name = name.replace('.', '_')
    return name + '_' if keyword.iskeyword(name) else name


def make_part(cls_name: str, doc: str, specs: Iterable[ParamSpec], prefix: str = '',
              renames: Mapping[str, str] | None = None, module: str | None = None) -> type:
    """
    Generate a frozen dataclass part with one field per spec (the spec's default).

    ``module`` is the module the class is bound in (for its repr and for
    pickling: bind it there under ``cls_name``).
    """
    specs = list(specs)
    by_name = {s.name: s for s in specs}
    if len(by_name) != len(specs):
        raise ValueError(f'{cls_name}: a parameter is declared twice')
    mapping = {field_name(s.name, prefix, renames): s.name for s in specs}
    if len(mapping) != len(specs):
        raise ValueError(f'{cls_name}: two parameters give the same field name')
    cls = make_dataclass(cls_name, [(f, Any, _frozen(by_name[p].default))
                                    for f, p in mapping.items()],
                         bases=(ConfigPart,), frozen=True,
                         namespace={'PARAMS': mapping, 'SPECS': by_name, '__doc__': doc})
    if module is not None:
        cls.__module__ = module
    return cls
