"""Schema entries (:class:`~rotor_bearing_sim.schema.ParamSpec`) declared as ROS 2 parameters,
the same way for every node.

- Each parameter is statically typed with the spec's type, so ``ros2 param set`` can never
  change it; an integer given for a float (a float list) is stored as a float (list): at
  declaration for ``-p`` / ``--params-file`` values, and for runtime changes in a
  pre-set-parameters callback. A rejected value leaves value and type as they were.
- The descriptor carries the description with its unit, ``additional_constraints`` = what the
  schema allows (``must be a number in (0, 1e+09]``), the read-only flag, and a range only when
  the schema's range is closed and finite: the descriptor never accepts what the schema refuses.
- A value given to the node is checked by the schema before it is declared (its one-line
  message, not rclpy's); a name the node does not know is an error, unless it came from a
  ``/**`` section of a params file, which every node reads: then it is only warned about.
"""
from __future__ import annotations

from functools import partial
from typing import Any, Callable, Iterable, Mapping, Sequence

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..schema import ConfigError, ListSpec, ParamSpec, check, coerce, is_builtin

_TYPES = {float: Parameter.Type.DOUBLE, int: Parameter.Type.INTEGER, bool: Parameter.Type.BOOL,
          str: Parameter.Type.STRING}


def plain(value: Any) -> Any:
    """A ROS parameter value as the schema takes it (arrays as lists)."""
    return value if isinstance(value, (bool, int, float, str)) or value is None else list(value)


def parameter_type(spec: ParamSpec) -> Parameter.Type:
    if isinstance(spec, ListSpec):
        return Parameter.Type.INTEGER_ARRAY if spec.item is int else Parameter.Type.DOUBLE_ARRAY
    if spec.kind is list:
        return Parameter.Type.DOUBLE_ARRAY if spec.length else Parameter.Type.STRING_ARRAY
    return _TYPES[spec.kind]


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """Description with unit, the allowed values, read-only flag and (closed) range."""
    unit = f" [{spec.unit}]" if spec.unit else ""
    d = ParameterDescriptor(description=spec.description + unit, read_only=spec.read_only,
                            additional_constraints=f"must be {spec.allowed()}")
    bounds = spec.closed_range()
    if bounds is not None and spec.kind is float:
        d.floating_point_range = [FloatingPointRange(from_value=float(bounds[0]),
                                                     to_value=float(bounds[1]), step=0.0)]
    elif bounds is not None and spec.kind is int:
        d.integer_range = [IntegerRange(from_value=int(bounds[0]), to_value=int(bounds[1]),
                                        step=1)]
    return d


def given(node: Node) -> dict[str, Any]:
    """The values of this node's ``-p`` / ``--params-file`` arguments (and
    ``parameter_overrides``), before any is declared."""
    return {n: plain(p.value) for n, p in getattr(node, "_parameter_overrides", {}).items()}


def check_names(node: Node, known: Iterable[str], shared: frozenset[str],
                unknown: Callable[[str, Any], None] | None = None) -> None:
    """ConfigError for a name given to this node that is not in ``known`` (``unknown`` may
    raise a more telling one first); a warning for those that came from a ``/**`` section."""
    values, known = given(node), set(known)
    for name in sorted(set(values) - known - shared):
        if not is_builtin(name):
            if unknown is not None:
                unknown(name, values[name])
            raise ConfigError(f"unknown parameter '{name}'")
    for name in sorted((set(values) & shared) - known):
        if not is_builtin(name):
            node.get_logger().warning(f"ignoring unknown parameter '{name}' (from a /** "
                                      "section)")


def declare(node: Node, specs: Sequence[ParamSpec], shared: frozenset[str] = frozenset(),
            unknown: Callable[[str, Any], None] | None = None) -> dict[str, Any]:
    """Declare ``specs`` on ``node`` (see the module docstring) and keep their types for
    runtime changes; returns ``{name: value checked by the schema}`` (None: a spec without
    default that was not given)."""
    by_name = {s.name: s for s in specs}
    check_names(node, by_name, shared, unknown)
    values = given(node)
    overrides = getattr(node, "_parameter_overrides", {})
    out = {}
    for spec in specs:
        if spec.name in values:  # the schema's message, not the descriptor's
            value = check(spec, spec.name, coerce(spec, values[spec.name]))
            overrides[spec.name] = Parameter(spec.name, value=plain(value))
        # no default, or an empty list (which has no ROS type): declared by type, unset
        default = spec.default if spec.default not in (None, ()) else parameter_type(spec)
        value = node.declare_parameter(spec.name, default, descriptor(spec)).value
        out[spec.name] = None if value is None else check(spec, spec.name, plain(value))
    node.add_pre_set_parameters_callback(partial(_coerced, by_name))
    return out


def _coerced(specs: Mapping[str, ParamSpec], parameters: list[Parameter]) -> list[Parameter]:
    """Runtime changes in the declared types where that loses nothing (integer → float)."""
    out = []
    for p in parameters:
        spec = specs.get(p.name)
        value = plain(p.value)
        if spec is not None and p.type_ != parameter_type(spec):
            new = coerce(spec, value)
            if new is not value and new != []:
                p = Parameter(p.name, parameter_type(spec), new)
        out.append(p)
    return out


def refusal(specs: Mapping[str, ParamSpec],
            parameters: list[Parameter]) -> SetParametersResult | None:
    """The schema's reason for a runtime change of a writable parameter to a value of another
    type (one that :func:`coerce` cannot convert): rclpy's own check would reject it without
    naming the parameter. None if there is none (rclpy and the node's callbacks judge the
    rest: read-only, range, consistency)."""
    for p in parameters:
        spec = specs.get(p.name)
        if spec is None or spec.read_only or p.type_ == Parameter.Type.NOT_SET:
            continue
        value = coerce(spec, plain(p.value))
        try:
            check(spec, p.name, value)
        except ConfigError as e:
            if _type_of(value) != parameter_type(spec):
                return SetParametersResult(successful=False, reason=str(e))
    return None


def _type_of(value: Any) -> Parameter.Type | None:
    try:
        return Parameter.Type.from_parameter_value(value)
    except TypeError:  # e.g. a list mixing types
        return None
