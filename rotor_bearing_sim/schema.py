"""The generic parameter-schema machinery: one :class:`ParamSpec` per parameter (type, default,
unit, description, allowed values), the value check every tool applies, and the reading of ROS 2
parameters files (``<node>: ros__parameters: ...``, YAML 1.2 numbers) and ``NAME:=VALUE``
overrides. Every bad value raises :class:`ConfigError` with one line naming the parameter, the
value and what is allowed. Imports neither rclpy nor numpy: the CLIs, the configuration
(:mod:`rotor_bearing_sim.config`) and the nodes share it.
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from typing import Any, Mapping

import yaml

from .errors import ConfigError
from .safe_yaml import LimitedLoader

#: parameters every ROS 2 node has; accepted and ignored by the schemas
ROS_BUILTIN_PARAMETERS = ("use_sim_time", "start_type_description_service")


def is_builtin(name: str) -> bool:
    """A parameter rclpy itself declares (``use_sim_time``, ``qos_overrides.*``, ...)."""
    return name in ROS_BUILTIN_PARAMETERS or name.startswith("qos_overrides.")


class _Loader(LimitedLoader):
    """YAML 1.1 loader that reads scalars as the ROS 2 parameter parser does: ``18e-6`` is a
    number, a bare ``y``/``Y`` is true and ``n``/``N`` false; within the limits of
    :mod:`rotor_bearing_sim.safe_yaml`."""

    bool_values = {**yaml.SafeLoader.bool_values, "y": True, "n": False}


class _Dumper(yaml.SafeDumper):
    """YAML writer that quotes every string the ROS 2 parameter parser would read as
    something else (``'y'``, ``'18e-6'``)."""


for _cls in (_Loader, _Dumper):
    _cls.yaml_implicit_resolvers = {k: list(v) for k, v in
                                    yaml.SafeLoader.yaml_implicit_resolvers.items()}
    _cls.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?$"),
        list("-+0123456789."))
    _cls.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(r"^[yYnN]$"), list("yYnN"))


def load_yaml(stream):
    return yaml.load(stream, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass


def dump_yaml(doc: Any) -> str:
    """``doc`` as YAML that the ROS 2 parameter parser reads back unchanged (keys in order)."""
    return yaml.dump(doc, Dumper=_Dumper, sort_keys=False)


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: type, default, unit, description and allowed values.

    ``kind`` is float, int, bool, str or list. A str with ``choices`` is one of them, without
    any string. A list with ``length`` holds that many numbers (each within ±``high``); a list
    without holds distinct non-empty strings containing none of the characters ``forbid`` (by
    default '.', the separator of dotted parameter names) and none of ``reserved``. Numbers lie
    in [low, high] (``(`` if ``low_open``; None: unbounded); non-finite numbers are always
    refused.
    """

    name: str
    kind: type
    default: Any
    unit: str
    description: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    length: int | None = None  # for lists of floats
    read_only: bool = True  # False: may change while the node runs
    low_open: bool = False  # low bound excluded
    forbid: str = "."  # characters a string of a list of strings may not contain
    noun: str = "names"  # what a list of strings holds, for the error message
    reserved: tuple[str, ...] = ()  # strings a list of strings may not hold (names in use)

    def allowed(self) -> str:
        if self.choices:
            return "one of " + ", ".join(self.choices)
        if self.kind is bool:
            return "true or false"
        if self.kind is str:
            return "a string"
        if self.kind is list and self.length:
            return f"a list of {self.length} numbers"
        if self.kind is list:
            return f"a non-empty list of {self.noun}"
        return f"{'an integer' if self.kind is int else 'a number'} in {self.interval()}"

    def interval(self) -> str:
        """The allowed range of a number as written in messages: ``(0, 1e+09]``."""
        def number(v: float) -> str:
            return str(int(v)) if self.kind is int else f"{v:g}"

        lo = "-inf" if self.low is None else number(self.low)
        hi = "inf" if self.high is None else number(self.high)
        return f"{'(' if self.low_open or self.low is None else '['}{lo}, {hi}" \
               f"{')' if self.high is None else ']'}"

    def closed_range(self) -> tuple[float, float] | None:
        """(low, high) when the number range is closed and finite (what a ROS 2 descriptor can
        state exactly), else None."""
        if self.kind in (int, float) and self.low is not None and self.high is not None \
                and not self.low_open:
            return self.low, self.high
        return None


@dataclass(frozen=True)
class ListSpec(ParamSpec):
    """A list parameter of one item type (``int`` or ``float``: a ROS 2 integer or double
    array), of any length; ``low``/``high`` bound every item."""

    item: type = float

    def allowed(self) -> str:
        what = "integers" if self.item is int else "numbers"
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        return f"a list of {what}, each in [{lo}, {hi}]"

    def check_value(self, name: str, value: Any) -> tuple:
        items = value if isinstance(value, (list, tuple)) else None
        if items is None or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                    and math.isfinite(v) for v in items):
            raise ConfigError(f"parameter '{name}' = {value!r}: must be {self.allowed()}")
        if self.item is int and not all(float(v).is_integer() for v in items):
            raise ConfigError(f"parameter '{name}' = {value!r}: must be {self.allowed()}")
        vals = tuple(self.item(v) for v in items)
        if any((self.low is not None and v < self.low) or (self.high is not None and v > self.high)
               for v in vals):
            raise ConfigError(f"parameter '{name}' = {value!r}: must be {self.allowed()}")
        return vals


def coerce(spec: ParamSpec, value: Any) -> Any:
    """``value`` in the type ``spec`` declares where that loses nothing: an integer for a float
    (and integers in a list of numbers) becomes a float, a lone string for a list of strings a
    one-element list. Anything else is returned unchanged (:func:`check` judges it)."""
    def integer(v):
        return isinstance(v, int) and not isinstance(v, bool)

    if spec.kind is float and integer(value):
        return float(value)
    if isinstance(spec, ListSpec) and spec.item is float and isinstance(value, (list, tuple)) \
            and all(integer(v) or isinstance(v, float) for v in value):
        return [float(v) for v in value]
    if spec.kind is list and spec.length and isinstance(value, (list, tuple)) \
            and all(integer(v) or isinstance(v, float) for v in value):
        return [float(v) for v in value]
    if spec.kind is list and not spec.length and isinstance(value, str):
        return [value]
    return value


def check(spec: ParamSpec, name: str, value: Any) -> Any:
    """The normalised value (floats, tuples for lists) or ConfigError naming ``name``."""
    def bad(why: str = "") -> ConfigError:
        return ConfigError(f"parameter '{name}' = {value!r}: must be {spec.allowed()}"
                           + (f" ({why})" if why else ""))

    if isinstance(spec, ListSpec):
        return spec.check_value(name, value)
    if spec.kind is bool:
        if isinstance(value, bool):
            return value
        raise bad()
    if spec.kind is str:
        if isinstance(value, bool) and spec.choices:
            raise bad("a bare y or n in YAML is true or false: quote it")
        if not isinstance(value, str) or (spec.choices and value not in spec.choices):
            raise bad()
        return value
    if spec.kind is list:
        if not isinstance(value, (list, tuple)) or len(value) == 0:
            raise bad()
        if spec.length is None:  # list of strings
            if not all(isinstance(v, str) and v and not set(spec.forbid) & set(v)
                       for v in value):
                raise bad(f"{spec.noun} are non-empty" + (
                    f" and have no {' '.join(repr(c) for c in spec.forbid)}" if spec.forbid
                    else ""))
            if len(set(value)) != len(value):
                raise bad(f"{spec.noun} repeat")
            taken = [v for v in value if v in spec.reserved]
            if taken:
                raise bad(f"{taken[0]!r} is taken: {spec.noun} may not be "
                          + " or ".join(repr(r) for r in spec.reserved))
            return tuple(value)
        if len(value) != spec.length or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise bad()
        vals = tuple(float(v) for v in value)
        if not all(math.isfinite(v) for v in vals):
            raise bad("not finite")
        if spec.high is not None and max(abs(v) for v in vals) > spec.high:
            raise bad(f"each within ±{spec.high:g}")
        return vals
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise bad()
    if spec.kind is int:
        if isinstance(value, float) and not value.is_integer():
            raise bad()
        value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            raise bad()
    if spec.low is not None and (value < spec.low or (spec.low_open and value == spec.low)):
        raise bad()
    if spec.high is not None and value > spec.high:
        raise bad()
    return value


# --- files and overrides ---------------------------------------------------------------------
def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mapping → flat dotted names, as ROS 2 reads a parameters file."""
    out: dict[str, Any] = {}
    for k, v in tree.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def unflatten(flat: Mapping[str, Any]) -> dict[str, Any]:
    """Flat dotted names → nested mapping (inverse of :func:`flatten`)."""
    tree: dict[str, Any] = {}
    for k, v in flat.items():
        node = tree
        parts = k.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = v
    return tree


def load_params_document(path: str | os.PathLike, what: str = "parameters file") -> Any:
    """The parsed YAML of a parameters file (or of another YAML input, named ``what`` in the
    messages; None if empty or only comments); ConfigError (one line) if it cannot be read, is
    not UTF-8 or is not valid YAML."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise ConfigError(f"cannot read {what} '{path}': {e.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ConfigError(f"{what} '{path}' is not UTF-8 text (byte {e.start}: "
                          f"{raw[e.start:e.start + 1]!r})") from None
    if "\0" in text:
        raise ConfigError(f"{what} '{path}' is not text (NUL byte at {text.index(chr(0))})")
    try:
        return load_yaml(text)
    except yaml.YAMLError as e:
        raise ConfigError(f"{what} '{path}' is not valid YAML: {yaml_reason(e)}") from None


def yaml_reason(e: yaml.YAMLError) -> str:
    """A YAML error as one line: what is wrong and where (line, column)."""
    problem = getattr(e, "problem", None)
    if not problem:
        return " ".join(str(e).split())
    context, mark = getattr(e, "context", None), getattr(e, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
    return (f"{context}: " if context else "") + problem + where


def check_document_shape(doc: Any, where: str) -> None:
    """A parameters document is empty (None) or a mapping of node sections; anything else (a
    bare scalar, a list) is a ConfigError."""
    if doc is not None and not isinstance(doc, Mapping):
        what = {list: "a list", str: "a string", int: "an integer", float: "a number",
                bool: "a boolean"}.get(type(doc), type(doc).__name__)
        raise ConfigError(f"{where} is not a parameters file: it holds {what} ({doc!r:.40}), "
                          "not '<node name>: ros__parameters: ...'")


def read_params_file(path: str | os.PathLike, node_name: str) -> dict[str, Any]:
    """The flat parameters of ``node_name`` (or the ``/**`` wildcard) in a ROS 2 params file."""
    return params_from_document(load_params_document(path), f"parameters file '{path}'",
                                node_name)


def params_from_document(doc: Any, where: str, node_name: str) -> dict[str, Any]:
    """The flat parameters of ``node_name`` and of the ``/**`` wildcard in a parsed document;
    ConfigError if neither has a section."""
    if not isinstance(doc, Mapping):
        raise ConfigError(f"{where}: expected '{node_name}: ros__parameters: ...'")
    flat: dict[str, Any] = {}
    found = False
    for key in ("/**", node_name, "/" + node_name):
        node = doc.get(key)
        if isinstance(node, Mapping) and isinstance(node.get("ros__parameters"), Mapping):
            flat.update(flatten(node["ros__parameters"]))
            found = True
    if not found:
        raise ConfigError(f"{where}: no '{node_name}: ros__parameters:' section")
    return flat


def parse_override(text: str) -> tuple[str, Any]:
    """``NAME:=VALUE`` (the ``ros2 run ... -p`` syntax; VALUE is YAML) → (name, value)."""
    if ":=" not in text:
        raise ConfigError(f"parameter override '{text}': expected NAME:=VALUE")
    name, raw = text.split(":=", 1)
    try:
        value = load_yaml(raw) if raw.strip() else raw
    except yaml.YAMLError:
        value = raw
    return name.strip(), value
