"""rclpy glue of the QoS: the rclpy profiles of the twin's topics (their QoS is written in
:mod:`rotor_bearing_sim.interface`); for recording and replay message classes by type name, QoS
between rclpy and the recorded form (adapted as rosbag2 does), type hashes from discovery; and
the Fast DDS writer heartbeat the nodes use (:func:`use_fast_heartbeats`)."""
from __future__ import annotations

import importlib
import os
import tempfile
from typing import Sequence

from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from .. import interface
from ..recording import ros2_mcap as fmt
from ..recording.ros2_mcap import Qos


def profile(q: interface.TopicQos) -> QoSProfile:
    """The rclpy profile of one of the twin's QoS (reliable, keep-last)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=q.depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=(DurabilityPolicy.TRANSIENT_LOCAL if q.latched
                                  else DurabilityPolicy.VOLATILE))


ARRAYS = profile(interface.ARRAYS_QOS)
LATCHED = profile(interface.LATCHED_QOS)


def message_type(type_name: str) -> type:
    """The Python class of ``pkg/msg/Type``; LookupError if it is not installed."""
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != "msg":
        raise LookupError(f"not a message type: {type_name!r}")
    try:
        return getattr(importlib.import_module(f"{parts[0]}.msg"), parts[2])
    except (ImportError, AttributeError):
        raise LookupError(f"message type {type_name} is not installed") from None


def qos_from_rclpy(p: QoSProfile) -> Qos:
    return Qos(
        history=fmt.HISTORY[int(p.history)],
        depth=int(p.depth),
        reliability=fmt.RELIABILITY[int(p.reliability)],
        durability=fmt.DURABILITY[int(p.durability)],
        deadline_ns=p.deadline.nanoseconds,
        lifespan_ns=p.lifespan.nanoseconds,
        liveliness=fmt.LIVELINESS[int(p.liveliness)],
        liveliness_lease_duration_ns=p.liveliness_lease_duration.nanoseconds,
        avoid_ros_namespace_conventions=bool(p.avoid_ros_namespace_conventions),
    )


def _known(name: str, names: Sequence[str]) -> int:
    """rmw enum value of a recorded policy; 'unknown' becomes system_default."""
    return names.index(name) if name in names and name != "unknown" else 0


def offered_qos(endpoints) -> tuple[Qos, ...]:
    """The QoS profiles the publishers of a topic offer (rosbag2's ``offered_qos_profiles``)."""
    return tuple(qos_from_rclpy(e.qos_profile) for e in endpoints)


def type_hash(endpoints, type_name: str) -> str:
    """``RIHS01_...`` the publishers agree on ('' if they disagree); the installed type's hash
    when no publisher advertises one."""
    hashes = {str(e.topic_type_hash) for e in endpoints if e.topic_type_hash.version > 0}
    if len(hashes) > 1:
        return ""
    return hashes.pop() if hashes else fmt.installed_type_hash(type_name)


def subscription_qos(offered: Sequence[Qos], depth: int) -> QoSProfile:
    """rosbag2 ``adapt_request_to_offers``: reliable / transient-local only when every
    publisher offers it, so the subscription matches them all."""
    reliable = bool(offered) and all(q.reliability == "reliable" for q in offered)
    latched = bool(offered) and all(q.durability == "transient_local" for q in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def publisher_qos(offered: Sequence[Qos], depth: int, latched_depth: int = 10) -> QoSProfile:
    """rosbag2 ``adapt_offer_to_recorded_offers``: the recorded offer when all publishers
    agreed on the compatibility policies, else the default (reliable, volatile). History is
    keep-last ``depth``; for transient-local topics ``latched_depth`` (rosbag2's default
    history: a late subscriber gets the last few states, not the whole replay)."""
    if not offered or any(
            (q.reliability, q.durability, q.deadline_ns, q.liveliness,
             q.liveliness_lease_duration_ns)
            != (offered[0].reliability, offered[0].durability, offered[0].deadline_ns,
                offered[0].liveliness, offered[0].liveliness_lease_duration_ns)
            for q in offered):
        return QoSProfile(depth=depth)
    q = offered[0]
    latched = q.durability == "transient_local"
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=latched_depth if latched else depth,
        reliability=ReliabilityPolicy(_known(q.reliability, fmt.RELIABILITY)),
        durability=DurabilityPolicy(_known(q.durability, fmt.DURABILITY)),
        deadline=Duration(nanoseconds=q.deadline_ns),
        lifespan=Duration(nanoseconds=q.lifespan_ns),
        liveliness=LivelinessPolicy(_known(q.liveliness, fmt.LIVELINESS)),
        liveliness_lease_duration=Duration(nanoseconds=q.liveliness_lease_duration_ns),
        avoid_ros_namespace_conventions=q.avoid_ros_namespace_conventions)


# --- Fast DDS writer heartbeat ----------------------------------------------------------------
#: heartbeat period of the nodes' reliable writers, s. A reliable reader that missed a fragment
#: (a full shared-memory or socket buffer under load) asks for it again only when the writer's
#: heartbeat announces it; Fast DDS's default period is 3 s, longer than the nodes wait at exit
#: for acknowledgements (runtime.ACK_TIMEOUT_S). Heartbeats go out only while a writer has
#: unacknowledged messages.
HEARTBEAT_PERIOD_S = 0.2
#: the Fast DDS profile variables (Fast DDS 2.x of ROS 2 Jazzy reads the first) and the file
#: it reads from the working directory: set by the user, they are left alone
PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
PROFILE_IN_CWD = "DEFAULT_FASTRTPS_PROFILES.xml"
_WRITER_PROFILE = f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="rotor_bearing_sim_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>{int(HEARTBEAT_PERIOD_S * 1e9)}</nanosec>
        </heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
"""
_profile_file: str | None = None


def use_fast_heartbeats() -> bool:
    """Before the first node of the process is created: make HEARTBEAT_PERIOD_S the default
    heartbeat period of Fast DDS writers (a default data-writer profile in a private temporary
    file named by FASTRTPS_DEFAULT_PROFILES_FILE), unless another RMW is chosen or the user has
    a Fast DDS profile of their own. True if applied; :func:`forget_fast_heartbeats` undoes
    it once the node exists (Fast DDS reads the profile when it creates the participant)."""
    global _profile_file
    rmw = os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    if (_profile_file is not None or not rmw.startswith("rmw_fastrtps")
            or any(os.environ.get(v) for v in PROFILE_VARIABLES)
            or os.path.exists(PROFILE_IN_CWD)):
        return False
    fd, _profile_file = tempfile.mkstemp(prefix="rotor_bearing_sim_", suffix=".xml")
    with os.fdopen(fd, "w") as f:
        f.write(_WRITER_PROFILE)
    os.environ[PROFILE_VARIABLES[0]] = _profile_file
    return True


def forget_fast_heartbeats() -> None:
    """Remove the profile file and variable of :func:`use_fast_heartbeats` (if it applied)."""
    global _profile_file
    if _profile_file is None:
        return
    if os.environ.get(PROFILE_VARIABLES[0]) == _profile_file:
        del os.environ[PROFILE_VARIABLES[0]]
    try:
        os.unlink(_profile_file)
    except OSError:
        pass
    _profile_file = None
