"""What rosbag2 (Jazzy) puts in an MCAP file, without ROS: message definitions, QoS YAML and bag
metadata, each exactly as rosbag2 writes it so that ``ros2 bag``, Foxglove, the mcap CLI and
independent readers (rosbags, mcap_ros2) accept our files.

- Header profile ``ros2``; channel message encoding ``cdr``.
- One schema per type, named ``pkg/msg/Type``, encoding ``ros2msg``: the installed ``.msg`` text,
  then every dependency (depth first, sorted per level, each once) after a line of 80 ``=`` and
  ``MSG: pkg/Type`` (rosbag2_cpp ``LocalMessageDefinitionSource::get_full_text``); ``ros2idl``
  with ``IDL: ...`` sections when a ``.msg`` file is missing.
- Channel metadata ``offered_qos_profiles`` (rosbag2 QoS YAML, metadata version 9: policies as
  names) and ``topic_type_hash`` (``RIHS01_<sha256 hex>``).
- A metadata record ``rosbag2`` with ``serialized_metadata`` (the bag metadata YAML).
"""
from __future__ import annotations

import json
import os
import re
import sys
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from .. import safe_yaml
from ..errors import DefinitionNotFound

PROFILE = "ros2"
MESSAGE_ENCODING = "cdr"
METADATA_VERSION = 9
STORAGE_IDENTIFIER = "mcap"
METADATA_RECORD = "rosbag2"
METADATA_KEY = "serialized_metadata"
QOS_KEY = "offered_qos_profiles"
TYPE_HASH_KEY = "topic_type_hash"
SEPARATOR = "=" * 80 + "\n"
#: rmw's infinite duration (RMW_DURATION_INFINITE), ns
INFINITE_NS = 2**63 - 1
#: what rosbag2 writes as the start time of a bag without messages (time_point::max), ns
NO_START_NS = 2**63 - 1

# --- message definitions -------------------------------------------------------------------------
# rosbag2_cpp local_message_definition_source.cpp: field types of a .msg, #includes of an .idl
_MSG_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_IDL_INCLUDE = re.compile(r'(?:^|\n)#include\s+(?:"|<)([a-zA-Z0-9_/]+)\.idl(?:"|>)')
_PRIMITIVES = frozenset({"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16",
                         "uint16", "int32", "uint32", "int64", "uint64", "string"})
_ROS_NAME = "[a-zA-Z][a-zA-Z0-9_]*"
_TYPE_NAME = re.compile(rf"^({_ROS_NAME})/(?:({_ROS_NAME})/)?({_ROS_NAME})$")


def share_directory(package: str) -> Path:
    """``share/<package>`` of an installed ROS package: the ament index when one is set up
    (``AMENT_PREFIX_PATH``), else the Python prefix (where the PyPI wheels install it)."""
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(package))
    except (ImportError, LookupError, OSError, ValueError):
        return Path(sys.prefix) / "share" / package


def _split_type(type_name: str) -> tuple[str, str, str]:
    m = _TYPE_NAME.match(type_name)
    if m is None:
        raise DefinitionNotFound(f"not a ROS interface type name: {type_name!r}")
    return m.group(1), m.group(2) or "msg", m.group(3)


def _interface_file(type_name: str, ext: str) -> str:
    package, namespace, name = _split_type(type_name)
    path = share_directory(package) / namespace / f"{name}.{ext}"
    try:
        return path.read_text(encoding="utf-8")
    except OSError:
        raise DefinitionNotFound(f"{type_name}: no {path}") from None


def _dependencies(text: str, ext: str, package: str) -> list[str]:
    if ext == "idl":
        return sorted(set(_IDL_INCLUDE.findall(text)))
    deps = set()
    for t in _MSG_FIELD_TYPE.findall(text):
        if t not in _PRIMITIVES:
            deps.add(t if "/" in t else f"{package}/{t}")
    return sorted(deps)


def _full_text(root: str, ext: str) -> str:
    seen: set[str] = set()
    tag = "MSG: " if ext == "msg" else "IDL: "

    def append(type_name: str, depth: int) -> str:
        if depth <= 0:
            raise DefinitionNotFound(f"{root}: definition nests too deep")
        text = _interface_file(type_name, ext)
        out = text
        for dep in _dependencies(text, ext, _split_type(type_name)[0]):
            if dep not in seen:
                seen.add(dep)
                out += "\n" + SEPARATOR + tag + dep + "\n" + append(dep, depth - 1)
        return out

    text = append(root, 50)
    return text if ext == "msg" else SEPARATOR + tag + root + "\n" + text


@lru_cache(maxsize=None)
def message_definition(type_name: str) -> tuple[str, str]:
    """(schema encoding, schema text) of ``pkg/msg/Type`` from the installed interface files, as
    rosbag2 Jazzy stores it; ``("unknown", "")`` if neither ``.msg`` nor ``.idl`` files exist."""
    for encoding, ext in (("ros2msg", "msg"), ("ros2idl", "idl")):
        try:
            return encoding, _full_text(type_name, ext)
        except DefinitionNotFound:
            continue
    return "unknown", ""


@lru_cache(maxsize=None)
def installed_type_hash(type_name: str) -> str:
    """``RIHS01_...`` of a type from its installed ``.json`` type description, or ''."""
    try:
        doc = json.loads(_interface_file(type_name, "json"))
    except (DefinitionNotFound, ValueError):
        return ""
    for entry in doc.get("type_hashes", ()):
        if entry.get("type_name") == type_name:
            return str(entry.get("hash_string", ""))
    return ""


# --- QoS -----------------------------------------------------------------------------------------
# rmw enum values -> the names rosbag2 (metadata version >= 9) writes
HISTORY = ("system_default", "keep_last", "keep_all", "unknown")
RELIABILITY = ("system_default", "reliable", "best_effort", "unknown", "best_available")
DURABILITY = ("system_default", "transient_local", "volatile", "unknown", "best_available")
LIVELINESS = ("system_default", "automatic", "manual_by_node", "manual_by_topic", "unknown",
              "best_available")
# rmw "infinite" of Foxy-era bags (sec, nsec), read back as infinite (rosbag2 qos.cpp)
_FOXY_INFINITE = {(0x7FFFFFFF, 0xFFFFFFFF), (0x7FFFFFFF, 0x7FFFFFFF), divmod(INFINITE_NS, 10**9)}


@dataclass(frozen=True)
class Qos:
    """One QoS profile as rosbag2 records it; durations in ns (INFINITE_NS = infinite)."""

    history: str = "keep_last"
    depth: int = 10
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline_ns: int = 0
    lifespan_ns: int = 0
    liveliness: str = "system_default"
    liveliness_lease_duration_ns: int = 0
    avoid_ros_namespace_conventions: bool = False

    def as_dict(self) -> dict[str, Any]:
        """The rosbag2 YAML mapping (key order as rosbag2 writes it)."""
        return {
            "history": self.history,
            "depth": self.depth,
            "reliability": self.reliability,
            "durability": self.durability,
            "deadline": _duration(self.deadline_ns),
            "lifespan": _duration(self.lifespan_ns),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": _duration(self.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": self.avoid_ros_namespace_conventions,
        }

    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Qos":
        """Inverse of :meth:`as_dict`; also reads the integer policies of metadata version <= 8."""
        return Qos(
            history=_policy(d.get("history", "unknown"), HISTORY),
            depth=int(d.get("depth", 0)),
            reliability=_policy(d.get("reliability", "unknown"), RELIABILITY),
            durability=_policy(d.get("durability", "unknown"), DURABILITY),
            deadline_ns=_ns(d.get("deadline")),
            lifespan_ns=_ns(d.get("lifespan")),
            liveliness=_policy(d.get("liveliness", "unknown"), LIVELINESS),
            liveliness_lease_duration_ns=_ns(d.get("liveliness_lease_duration")),
            avoid_ros_namespace_conventions=bool(d.get("avoid_ros_namespace_conventions", False)),
        )


def _duration(ns: int) -> dict[str, int]:
    sec, nsec = divmod(int(ns), 10**9)
    return {"sec": sec, "nsec": nsec}


def _ns(d: Any) -> int:
    if not isinstance(d, Mapping):
        return 0
    sec, nsec = d.get("sec", 0), d.get("nsec", 0)
    if (sec, nsec) in _FOXY_INFINITE:
        return INFINITE_NS
    ns = float(sec) * 1e9 + float(nsec)  # ValueError, TypeError: not numbers
    if not ns >= 0.0:
        raise ValueError(f"duration {d!r}: negative or not a number")
    return INFINITE_NS if ns >= INFINITE_NS else int(sec) * 10**9 + int(nsec)


def _policy(value: Any, names: Sequence[str]) -> str:
    if isinstance(value, int) and not isinstance(value, bool):
        return names[value] if 0 <= value < len(names) else "unknown"
    value = str(value).lower()
    return value if value in names else "unknown"


def qos_profiles_yaml(profiles: Iterable[Qos]) -> str:
    """The ``offered_qos_profiles`` channel metadata string (yaml-cpp ``Dump`` of the list)."""
    return to_yaml([p.as_dict() for p in profiles])


def parse_qos_profiles(text: str) -> list[Qos]:
    """Read an ``offered_qos_profiles`` string (any rosbag2 metadata version)."""
    if not text or not text.strip():
        return []
    items = safe_yaml.load(text)
    return [Qos.from_dict(d) for d in items if isinstance(d, Mapping)] \
        if isinstance(items, list) else []


# --- bag metadata --------------------------------------------------------------------------------
@dataclass
class TopicStats:
    """A recorded topic and how many messages it has."""

    name: str
    type: str
    offered_qos: tuple[Qos, ...]
    type_hash: str
    message_count: int = 0


@dataclass
class FileStats:
    """One MCAP file of a bag: relative path, log-time span (ns) and message count."""

    path: str
    start_ns: int = NO_START_NS
    end_ns: int = 0
    message_count: int = 0

    def add(self, log_time_ns: int) -> None:
        self.start_ns = min(self.start_ns, log_time_ns)
        self.end_ns = max(self.end_ns, log_time_ns)
        self.message_count += 1

    @property
    def duration_ns(self) -> int:
        return max(0, self.end_ns - self.start_ns) if self.message_count else 0


def bag_metadata_yaml(topics: Sequence[TopicStats], files: Sequence[FileStats],
                      ros_distro: str | None = None, top_key: bool = False) -> str:
    """rosbag2 BagMetadata (version 9) as YAML: the ``serialized_metadata`` of the ``rosbag2``
    metadata record, or with ``top_key`` the ``metadata.yaml`` of a bag directory."""
    counted = [f for f in files if f.message_count]
    start = min((f.start_ns for f in counted), default=NO_START_NS)
    end = max((f.end_ns for f in counted), default=start)
    distro = ros_distro if ros_distro is not None else os.environ.get("ROS_DISTRO", "jazzy")
    doc: dict[str, Any] = {
        "version": METADATA_VERSION,
        "storage_identifier": STORAGE_IDENTIFIER,
        "duration": {"nanoseconds": max(0, end - start) if counted else 0},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(f.message_count for f in files),
        "topics_with_message_count": [
            {"topic_metadata": {"name": t.name, "type": t.type,
                                "serialization_format": MESSAGE_ENCODING,
                                "offered_qos_profiles": [q.as_dict() for q in t.offered_qos],
                                "type_description_hash": t.type_hash},
             "message_count": t.message_count}
            for t in topics],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f.path for f in files],
        "files": [{"path": f.path,
                   "starting_time": {"nanoseconds_since_epoch": f.start_ns},
                   "duration": {"nanoseconds": f.duration_ns},
                   "message_count": f.message_count} for f in files],
        "custom_data": None,
        "ros_distro": distro,
    }
    return to_yaml({"rosbag2_bagfile_information": doc} if top_key else doc)


# --- yaml-cpp block style ------------------------------------------------------------------------
_PLAIN = re.compile(r"[A-Za-z_/][A-Za-z0-9_./:\-]*")
_RESERVED = frozenset({"true", "false", "yes", "no", "on", "off", "y", "n", "null", "~"})


def _scalar(v: Any) -> str:
    if v is None:
        return "~"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    s = str(v)
    if _PLAIN.fullmatch(s) and s.lower() not in _RESERVED:
        return s
    return json.dumps(s)


def _block(v: Any) -> bool:
    return isinstance(v, (dict, list)) and len(v) > 0


def _lines(v: Any, indent: int) -> list[str]:
    pad = " " * indent
    if isinstance(v, dict) and v:
        out = []
        for k, x in v.items():
            if _block(x):
                out.append(f"{pad}{k}:")
                out += _lines(x, indent + 2)
            else:
                out.append(f"{pad}{k}: {_inline(x)}")
        return out
    if isinstance(v, list) and v:
        out = []
        for x in v:
            sub = _lines(x, indent + 2) if _block(x) else [" " * (indent + 2) + _inline(x)]
            out.append(pad + "- " + sub[0][indent + 2:])
            out += sub[1:]
        return out
    return [pad + _inline(v)]


def _inline(v: Any) -> str:
    if isinstance(v, dict):
        return "{}"
    if isinstance(v, list):
        return "[]"
    return _scalar(v)


def to_yaml(value: Any) -> str:
    """YAML in the block style of yaml-cpp's ``YAML::Dump`` (what rosbag2 writes), no final
    newline."""
    return "\n".join(_lines(value, 0))
