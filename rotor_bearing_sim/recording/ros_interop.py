"""The rclpy side of recording and replay: message classes by type name, QoS between rclpy and
the recorded form (adapted as rosbag2 does), type hashes from discovery, and the run loop the
recorder and player share (SIGINT/SIGTERM: stop, drain what has arrived, close, exit 0)."""
from __future__ import annotations

import importlib
import sys
import time
from typing import Callable, Sequence

import rclpy
from rclpy.duration import Duration
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy)
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

from ..config import ConfigError
from ..nodes import stop_request
from . import ros2_mcap as fmt
from .ros2_mcap import Qos

EXIT_USAGE = 2
#: longest wait at exit for reliable subscribers to acknowledge the last messages, s: above
#: Fast DDS's 3 s heartbeat period, after which a fragment lost under load is repaired (at 2 s
#: the last large message of a busy run was sometimes lost)
ACK_TIMEOUT_S = 10.0


def wait_for_acks(publishers, logger, timeout_s: float = ACK_TIMEOUT_S) -> None:
    """Wait (at most ``timeout_s`` in all) until every subscriber of each reliable publisher
    has acknowledged its messages; ``logger`` warns with the topics still unacknowledged."""
    deadline = time.monotonic() + timeout_s
    missing = []
    for pub in publishers:
        if pub.qos_profile.reliability != ReliabilityPolicy.RELIABLE:
            continue
        left = max(0.0, deadline - time.monotonic())
        if not pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))):
            missing.append(pub.topic_name)
    if missing:
        logger.warning("subscribers did not acknowledge the last messages of "
                       + ", ".join(missing))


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


class StoppableNode(Node):
    """A node :func:`run` can drive. ``finished`` ends the spin loop; ``stop`` then cancels its
    timers, the messages already received are taken (``callbacks_run`` counts message
    callbacks), and ``close`` runs last."""

    finished = False
    callbacks_run = 0

    def stop(self) -> None:
        """Stop producing work (timers, threads); messages already received are still taken."""

    def close(self) -> None:
        """Release what the node holds (files) before it is destroyed."""

    def declare_read_only(self, parameters: dict[str, tuple]) -> dict:
        """Declare ``{name: (default, description)}`` read-only parameters; their values. A
        value of the wrong type is a ConfigError naming the parameter."""
        values = {}
        for name, (default, description) in parameters.items():
            descriptor = ParameterDescriptor(description=description, read_only=True,
                                             dynamic_typing=isinstance(default, float))
            try:
                values[name] = self.declare_parameter(name, default, descriptor).value
            except (InvalidParameterTypeException, InvalidParameterValueException) as e:
                kind = {str: "a string", list: "a list of strings", int: "an integer",
                        float: "a number", bool: "true or false"}[type(default)]
                raise ConfigError(f"parameter '{name}': must be {kind} ({e})") from None
        return values


def usage(prog: str, doc: str, parameters: dict[str, tuple]) -> str:
    """``--help`` text: the node's docstring and its parameters (name, default, description)."""
    lines = [f"usage: {prog} [--ros-args -p NAME:=VALUE ...]", "", doc.strip(), "",
             "parameters:"]
    lines += [f"  {name} (default {default!r}): {text}"
              for name, (default, text) in parameters.items()]
    return "\n".join(lines)


def bad_parameter(name: str, value, allowed: str) -> ConfigError:
    """The error for a node parameter, worded as the configuration schema words its own."""
    return ConfigError(f"parameter '{name}' = {value!r}: must be {allowed}")


def run(prog: str, make_node: Callable[[], StoppableNode], args=None, help_text: str = "",
        drain_s: float = 2.0, executor: Callable[[], Executor] = SingleThreadedExecutor) -> int:
    """Spin a node until SIGINT/SIGTERM (or ``node.finished``), take the messages that have
    already arrived (for at most ``drain_s``), close and destroy it. A stop requested before
    (:mod:`rotor_bearing_sim.nodes.stop_request`, while the node module imported) returns 0
    without starting the node. Returns the exit status: 0; 2 with one line on stderr for a bad
    parameter or argument."""
    extra = remove_ros_args(sys.argv if args is None else args)[1:]
    if "-h" in extra or "--help" in extra:
        print(help_text)
        return 0
    if extra:
        print(f"{prog}: error: unexpected argument {extra[0]!r} (parameters are set with "
              f"--ros-args -p NAME:=VALUE)", file=sys.stderr)
        return EXIT_USAGE
    previous = stop_request.handle_signals()
    try:
        if stop_request.REQUESTED.is_set():
            return 0
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        try:
            return _spin(prog, make_node, drain_s, executor)
        finally:
            rclpy.try_shutdown()
    finally:
        stop_request.restore(previous)


def _spin(prog: str, make_node, drain_s: float, executor) -> int:
    """Build the node, spin it until a stop is requested or it finishes, drain, close and
    destroy it (both, whatever raises); the exit status."""
    try:
        node = make_node()
    except ConfigError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    try:
        spinner = executor()
        spinner.add_node(node)
        try:
            while not stop_request.REQUESTED.is_set() and not node.finished:
                spinner.spin_once(timeout_sec=0.1)
            node.stop()
            deadline = time.monotonic() + drain_s
            while time.monotonic() < deadline:
                before = node.callbacks_run
                spinner.spin_once(timeout_sec=0.02)
                if node.callbacks_run == before:
                    break
        except ExternalShutdownException:
            pass
        return 0
    finally:
        try:
            node.close()
        finally:
            node.destroy_node()
