"""
Typed, validated parameter declarations shared by the core and the nodes.

A :class:`ParamSpec` is declared once (name, default, description, range,
choices) and from it the ROS nodes build their ``ParameterDescriptor`` and
live ``on_set_parameters`` validation, the scenario loader validates YAML
files, and the README table is generated (``vs-ros params``).  No ROS import.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any, Callable, Iterable, Mapping, Sequence


class ParameterError(ValueError):
    """A parameter value was rejected; the message says why."""


_TYPES = (bool, int, float, str, 'float[]', 'str[]', 'int[]')


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: name, default, description, and what values it accepts."""

    name: str
    default: Any
    description: str
    type: Any = None  # noqa: A003
    min: float | None = None  # noqa: A003
    max: float | None = None  # noqa: A003
    min_exclusive: bool = False
    choices: tuple | None = None
    length: int | None = None
    min_length: int = 0
    dynamic: bool = False
    check: Callable[[Any], str | None] | None = field(default=None, compare=False)

    def __post_init__(self):
        if self.type is None:
            d = self.default
            if isinstance(d, bool):
                t = bool
            elif isinstance(d, int):
                t = int
            elif isinstance(d, float):
                t = float
            elif isinstance(d, str):
                t = str
            elif isinstance(d, (list, tuple)):
                t = 'str[]' if d and isinstance(d[0], str) else 'float[]'
            else:
                raise TypeError(f'{self.name}: cannot infer a type from {d!r}')
            object.__setattr__(self, 'type', t)
        if self.type not in _TYPES:
            raise TypeError(f'{self.name}: unsupported type {self.type!r}')
        if isinstance(self.default, tuple):
            object.__setattr__(self, 'default', list(self.default))
        self.validate(self.default)

    def validate(self, value: Any) -> Any:
        """Return ``value`` coerced to the declared type, or raise :class:`ParameterError`."""
        v = self._coerce(value)
        if self.type in (int, float):
            self._check_range(v)
        if self.type in ('float[]', 'int[]'):
            for x in v:
                self._check_range(x)
        if self.choices is not None:
            items = v if isinstance(v, list) else [v]
            for x in items:
                if x not in self.choices:
                    raise ParameterError(
                        f'{self.name}: {x!r} is not one of {", ".join(map(str, self.choices))}')
        if isinstance(v, list):
            if self.length is not None and len(v) != self.length:
                raise ParameterError(f'{self.name}: expected {self.length} values, got {len(v)}')
            if len(v) < self.min_length:
                raise ParameterError(
                    f'{self.name}: expected at least {self.min_length} values, got {len(v)}')
        if self.check is not None:
            reason = self.check(v)
            if reason:
                raise ParameterError(f'{self.name}: {reason}')
        return v

    def _coerce(self, value: Any) -> Any:
        t = self.type
        if t is bool:
            if isinstance(value, bool):
                return value
            raise ParameterError(f'{self.name}: expected a boolean, got {value!r}')
        if t is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParameterError(f'{self.name}: expected an integer, got {value!r}')
            return int(value)
        if t is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f'{self.name}: expected a number, got {value!r}')
            v = float(value)
            if not math.isfinite(v):
                raise ParameterError(f'{self.name}: must be finite, got {value!r}')
            return v
        if t is str:
            if not isinstance(value, str):
                raise ParameterError(f'{self.name}: expected a string, got {value!r}')
            return value
        if not isinstance(value, (list, tuple)):
            try:
                value = list(value)
            except TypeError:
                raise ParameterError(f'{self.name}: expected a list, got {value!r}') from None
        if t == 'str[]':
            if not all(isinstance(x, str) for x in value):
                raise ParameterError(f'{self.name}: expected a list of strings, got {value!r}')
            return list(value)
        out = []
        for x in value:
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise ParameterError(f'{self.name}: expected a list of numbers, got {value!r}')
            if t == 'int[]' and not float(x).is_integer():
                raise ParameterError(f'{self.name}: expected integers, got {value!r}')
            xf = float(x)
            if not math.isfinite(xf):
                raise ParameterError(f'{self.name}: values must be finite, got {value!r}')
            out.append(int(xf) if t == 'int[]' else xf)
        return out

    def _check_range(self, v: float) -> None:
        if self.min is not None:
            if self.min_exclusive and not v > self.min:
                raise ParameterError(f'{self.name}: must be > {self.min:g}, got {v:g}')
            if not self.min_exclusive and v < self.min:
                raise ParameterError(f'{self.name}: must be >= {self.min:g}, got {v:g}')
        if self.max is not None and v > self.max:
            raise ParameterError(f'{self.name}: must be <= {self.max:g}, got {v:g}')

    def type_name(self) -> str:
        """Human-readable type (for docs)."""
        return self.type if isinstance(self.type, str) else self.type.__name__

    def range_text(self) -> str:
        """Human-readable accepted values (for docs and descriptors)."""
        parts = []
        if self.choices is not None:
            parts.append('one of: ' + ', '.join(map(str, self.choices)))
        if self.min is not None or self.max is not None:
            lo = '(' if self.min_exclusive else '['
            lo += '-inf' if self.min is None else f'{self.min:g}'
            hi = 'inf)' if self.max is None else f'{self.max:g}]'
            parts.append(f'{lo}, {hi}')
        if self.length is not None:
            parts.append(f'{self.length} values')
        return '; '.join(parts)


class ParamSchema:
    """An ordered set of :class:`ParamSpec` for one node (or the whole scenario)."""

    def __init__(self, specs: Iterable[ParamSpec]):
        self.specs: dict[str, ParamSpec] = {}
        for s in specs:
            if s.name in self.specs:
                raise ValueError(f'duplicate parameter {s.name}')
            self.specs[s.name] = s

    def __iter__(self):
        return iter(self.specs.values())

    def __contains__(self, name: str) -> bool:
        return name in self.specs

    def __getitem__(self, name: str) -> ParamSpec:
        return self.specs[name]

    def defaults(self) -> dict[str, Any]:
        """All defaults as a flat dict."""
        return {n: s.default for n, s in self.specs.items()}

    def resolve(self, values: Mapping[str, Any], strict: bool = False) -> dict[str, Any]:
        """
        Defaults overridden by ``values``, every value validated.

        Unknown names raise when ``strict`` (they are ignored otherwise, as ROS
        ignores undeclared entries of a parameter file).
        """
        out = self.defaults()
        for k, v in values.items():
            if k not in self.specs:
                if strict:
                    raise ParameterError(f'unknown parameter {k!r}')
                continue
            out[k] = self.specs[k].validate(v)
        return out


def merge_schemas(*schemas: ParamSchema) -> ParamSchema:
    """One schema holding the specs of several (names must not clash)."""
    specs: list[ParamSpec] = []
    for s in schemas:
        specs.extend(s)
    return ParamSchema(specs)


def flatten(d: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    """Flatten nested YAML mappings to ROS dotted parameter names."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        name = f'{prefix}{k}'
        if isinstance(v, Mapping):
            out.update(flatten(v, name + '.'))
        else:
            out[name] = v
    return out


def check_positive_all(values: Sequence[float]) -> str | None:
    """Check helper: every element > 0."""
    return None if all(x > 0 for x in values) else 'every value must be > 0'
