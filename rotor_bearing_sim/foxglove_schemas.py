"""The ``ros2msg`` schemas that the live view (``spindle_live``) gives Foxglove, without ROS.

- A topic's schema is its message definition as rosbag2 stores it in an MCAP file
  (:func:`rotor_bearing_sim.recording.ros2_mcap.message_definition`), so that the shipped
  layout decodes the live topics as it decodes a recording.
- A service's request and response schemas are the two halves of its installed ``.srv`` file
  (split at the ``---`` line), each followed by the definitions of the message types it uses.
- A node's parameter is named ``<node>.<parameter>`` in Foxglove (``/spindle_sim.speed_rpm``),
  as ``foxglove_bridge`` names them.
"""
from __future__ import annotations

import re

from .errors import SchemaNotFound
from .recording.ros2_mcap import SEPARATOR, message_definition, share_directory

ENCODING = "ros2msg"
_FIELD_TYPE = re.compile(r"^\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+\w", re.MULTILINE)
_PRIMITIVES = frozenset({"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16",
                         "uint16", "int32", "uint32", "int64", "uint64", "string", "wstring"})


def topic_schema(type_name: str) -> str:
    """The ``ros2msg`` text of message type ``pkg/msg/Type``; SchemaNotFound if it is not
    installed as a ``.msg`` file."""
    encoding, text = message_definition(type_name)
    if encoding != ENCODING:
        raise SchemaNotFound(f"{type_name}: no installed .msg definition")
    return text


def _with_dependencies(text: str, package: str) -> str:
    """A ``.msg`` text followed by the definition of every message type it names."""
    out = text.strip("\n")
    for t in sorted(set(_FIELD_TYPE.findall(text)) - _PRIMITIVES):
        full = t if "/" in t else f"{package}/{t}"
        pkg, _, name = full.partition("/")
        out += "\n" + SEPARATOR + f"MSG: {full}\n" + topic_schema(f"{pkg}/msg/{name}")
    return out


def service_schemas(type_name: str) -> tuple[str, str]:
    """(request, response) ``ros2msg`` texts of service type ``pkg/srv/Type``; SchemaNotFound
    if its ``.srv`` file is not installed."""
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != "srv":
        raise SchemaNotFound(f"not a service type: {type_name!r}")
    path = share_directory(parts[0]) / "srv" / f"{parts[2]}.srv"
    try:
        text = path.read_text(encoding="utf-8")
    except OSError:
        raise SchemaNotFound(f"{type_name}: no {path}") from None
    halves = re.split(r"^---\s*$", text, maxsplit=1, flags=re.MULTILINE)
    if len(halves) != 2:
        raise SchemaNotFound(f"{type_name}: {path} has no '---' line")
    request, response = (_with_dependencies(h, parts[0]) for h in halves)
    return request, response


def parameter_name(node: str, parameter: str) -> str:
    """Foxglove's name of ``parameter`` of the node ``node`` (fully qualified)."""
    return f"{node}.{parameter}"


def split_parameter_name(name: str, nodes) -> tuple[str, str] | None:
    """(node, parameter) of a Foxglove parameter name, the node one of ``nodes`` (fully
    qualified names; the longest that matches); None if it names none of them."""
    for node in sorted(nodes, key=len, reverse=True):
        if name.startswith(node + ".") and len(name) > len(node) + 1:
            return node, name[len(node) + 1:]
    return None
