"""
Declare a node's parameters from a :class:`~vs_ros.core.params.ParamSchema`.

Each spec becomes a declared parameter with a ``ParameterDescriptor``
(description, range, read-only unless ``dynamic``).  Changes at run time go
through ``add_on_set_parameters_callback``: every value is validated by the
same spec the YAML loader uses; a bad value is rejected with the reason and
the old value kept.  A node can add a cross-parameter check (``extra``).
"""

from __future__ import annotations

from typing import Any, Callable

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
from rclpy.node import Node
from rclpy.parameter import Parameter

from .overrides import check_process_overrides
from ..core.params import ParameterError, ParamSchema, ParamSpec

_PTYPE = {
    bool: ParameterType.PARAMETER_BOOL,
    int: ParameterType.PARAMETER_INTEGER,
    float: ParameterType.PARAMETER_DOUBLE,
    str: ParameterType.PARAMETER_STRING,
    'float[]': ParameterType.PARAMETER_DOUBLE_ARRAY,
    'int[]': ParameterType.PARAMETER_INTEGER_ARRAY,
    'str[]': ParameterType.PARAMETER_STRING_ARRAY,
}


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """Return the ROS descriptor of one spec (ranges where ROS can express them)."""
    d = ParameterDescriptor()
    d.name = spec.name
    d.type = _PTYPE[spec.type]
    extra = spec.range_text()
    d.description = spec.description
    d.additional_constraints = extra
    d.read_only = not spec.dynamic
    # statically typed: `fu: 500` or `ros2 param set … lambda 1` for a double is coerced to a
    # double before rclpy checks the type (:func:`coerce`), so the declared type is kept
    d.dynamic_typing = False
    if spec.type is float and spec.min is not None and spec.max is not None:
        d.floating_point_range = [FloatingPointRange(
            from_value=float(spec.min), to_value=float(spec.max), step=0.0)]
    if spec.type is int and spec.min is not None and spec.max is not None:
        d.integer_range = [IntegerRange(from_value=int(spec.min), to_value=int(spec.max),
                                        step=1)]
    return d


def coerce(spec: ParamSpec, param: Parameter) -> Parameter:
    """Return ``param`` as the spec's type where that loses nothing (an int for a double)."""
    t = param.type_
    if spec.type is float and t is Parameter.Type.INTEGER:
        return Parameter(param.name, Parameter.Type.DOUBLE, float(param.value))
    if spec.type == 'float[]' and t is Parameter.Type.INTEGER_ARRAY:
        return Parameter(param.name, Parameter.Type.DOUBLE_ARRAY, [float(x) for x in param.value])
    return param


class DeclaredParameters:
    """Declares a schema on a node, keeps validated values, validates changes."""

    def __init__(self, node: Node, schema: ParamSchema,
                 on_change: Callable[[dict[str, Any]], None] | None = None,
                 extra: Callable[[dict[str, Any]], str | None] | None = None):
        self.node = node
        self.schema = schema
        self._on_change = on_change
        self._extra = extra
        self.values: dict[str, Any] = {}
        # validate the start-up values (from YAML / command line) before accepting them
        overrides = getattr(node, '_parameter_overrides', {})
        for spec in schema:
            if spec.name in overrides:   # YAML / command line value: our reason, not rclpy's
                try:
                    spec.validate(overrides[spec.name].value)
                except ParameterError as exc:
                    raise ParameterError(
                        f'{node.get_name()}: invalid start-up value: {exc}') from None
                overrides[spec.name] = coerce(spec, overrides[spec.name])
            # rclpy refuses a double array given with int items (e.g. [0, -0.15, …])
            default = ([float(x) for x in spec.default] if spec.type == 'float[]'
                       else spec.default)
            p = node.declare_parameter(spec.name, default, descriptor(spec))
            try:
                self.values[spec.name] = spec.validate(p.value)
            except ParameterError as exc:
                raise ParameterError(f'{node.get_name()}: invalid start-up value: {exc}') from None
        # a typo in a parameter file or a -p: refused before the node does anything
        check_process_overrides(node)
        if extra is not None:
            reason = extra(self.values)
            if reason:
                raise ParameterError(f'{node.get_name()}: {reason}')
        node.add_pre_set_parameters_callback(self._coerce)
        node.add_on_set_parameters_callback(self._validate)
        node.add_post_set_parameters_callback(self._apply)
        self._pending: dict[str, Any] = {}

    def __getitem__(self, name: str) -> Any:
        return self.values[name]

    def _coerce(self, params) -> list:
        """Before rclpy's type check: an Integer given to a double parameter becomes a double."""
        return [coerce(self.schema.specs[p.name], p) if p.name in self.schema.specs else p
                for p in params]

    def _validate(self, params) -> SetParametersResult:
        candidate = dict(self.values)
        pending = {}
        for p in params:
            spec = self.schema.specs.get(p.name)
            if spec is None:
                continue  # e.g. use_sim_time, handled by rclpy
            if not spec.dynamic:
                return SetParametersResult(successful=False,
                                           reason=f'{p.name} is read-only at run time')
            try:
                v = spec.validate(p.value)
            except ParameterError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            candidate[p.name] = v
            pending[p.name] = v
        if self._extra is not None:
            reason = self._extra(candidate)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        self._pending = pending
        return SetParametersResult(successful=True)

    def _apply(self, params) -> None:
        if not self._pending:
            return
        self.values.update(self._pending)
        changed, self._pending = self._pending, {}
        if self._on_change is not None:
            self._on_change(changed)
