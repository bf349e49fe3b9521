"""spindle_live: the twin and its condition monitor, live in Foxglove over WebSocket.

Serves the ROS 2 topics it discovers (the twin's, the monitor's, a second twin's under a
namespace: each as soon as a publisher appears) on a Foxglove WebSocket server
(foxglove-sdk). Each topic carries its ros2msg schema, as the recorder writes it into an MCAP
file, so the shipped layout (config/foxglove_layout.json) shows the live topics as it shows a
log. The CDR bytes are forwarded as received; a topic is subscribed in ROS only while a
Foxglove client subscribes to it.

    spindle_live --ros-args -p port:=8765
    then in Foxglove: Open connection → Foxglove WebSocket → ws://127.0.0.1:8765

Steering: the parameters of the nodes named in ``nodes`` (any namespace) appear in Foxglove's
parameter panel as ``<node>.<parameter>`` (``/spindle_sim.speed_rpm``); a change goes to the
node's own set_parameters service, so its checks apply as for ``ros2 param set``, and a refusal
comes back as an error status carrying the node's reason; a change made elsewhere (``ros2
param set``) reaches the clients subscribed to that parameter. Their services (the twin's
``~/reset`` and ``~/pause``) can be called from the Service Call panel (CDR requests).

The server binds to ``host`` (default loopback: only this machine can connect). Every client
has an outbox of ``backlog`` messages: a client that does not keep up loses the oldest, the
twin never waits for it. /diagnostics (status ``spindle_live: server``, once a second) gives
the URL, the clients, the messages forwarded and the messages lost by clients that do not keep
up (WARN while one stalls; counted from the connections' send queues, as foxglove-sdk drops
without counting). A client that disconnects, or whose process dies, is forgotten at once.
"""
from __future__ import annotations

import re
import threading
from collections import defaultdict
from functools import partial
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterEvent
from rcl_interfaces.msg import ParameterType as RosType
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from rclpy.clock import Clock, ClockType
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter as RosParameter
from rclpy.parameter import parameter_value_to_python
from rclpy.serialization import deserialize_message, serialize_message

from .. import interface
from ..foxglove_schemas import (
    ENCODING,
    SchemaNotFound,
    parameter_name,
    service_schemas,
    split_parameter_name,
    topic_schema,
)
from ..schema import ConfigError, ParamSpec
from .qos import message_type, offered_qos, subscription_qos
from .runtime import StoppableNode, bad_parameter, run, usage

NODE_NAME = "spindle_live"
MESSAGE_ENCODING = "cdr"
#: how often the ROS graph is searched for topics, nodes and services, s
DISCOVERY_PERIOD_S = 0.1
DIAGNOSTICS_PERIOD_S = 1.0
#: messages queued per topic in the ROS subscription while the node is busy
QUEUE_DEPTH = 1000
#: longest wait for a steered node's parameter or service call, s
CALL_TIMEOUT_S = 5.0
PARAMETER_EVENTS = "/parameter_events"
#: the ROS services of every node that Foxglove's parameter panel covers
PARAMETER_SERVICE_TYPES = frozenset({
    "rcl_interfaces/srv/DescribeParameters", "rcl_interfaces/srv/GetParameterTypes",
    "rcl_interfaces/srv/GetParameters", "rcl_interfaces/srv/ListParameters",
    "rcl_interfaces/srv/SetParameters", "rcl_interfaces/srv/SetParametersAtomically",
    "rcl_interfaces/srv/GetLoggerLevels", "rcl_interfaces/srv/SetLoggerLevels",
    "type_description_interfaces/srv/GetTypeDescription"})

PARAMETERS = (
    ParamSpec("host", str, "127.0.0.1", "", "address the WebSocket server binds to: 127.0.0.1 "
              "= this machine only; 0.0.0.0 = every network interface (anyone who can reach "
              "the machine sees the topics and can change the steered nodes' parameters)"),
    ParamSpec("port", int, 8765, "", "TCP port of the WebSocket server; 0 = any free port",
              0, 65535),
    ParamSpec("nodes", list, ["spindle_sim", "spindle_monitor"], "", "names of the nodes (in "
              "any namespace) whose parameters and services Foxglove may use",
              noun="node names"),
    ParamSpec("backlog", int, 1024, "messages", "messages queued per client; a client that "
              "does not keep up loses the oldest", 1, 1 << 20),
)


def _ros_value(value):
    """A Foxglove parameter value as rclpy takes it (tuples of one type as lists)."""
    return list(value) if isinstance(value, tuple) else value


class SpindleLive(StoppableNode):
    """The bridge. ROS side (executor thread): discovery, subscriptions, service clients,
    diagnostics. Foxglove side (the SDK's threads): the listener callbacks, which only touch
    the client bookkeeping (under a lock) and call the steered nodes' services."""

    def __init__(self, shared_parameters: frozenset[str] = frozenset(), **node_options):
        super().__init__(NODE_NAME, **node_options)
        p = self.declare_schema(PARAMETERS, shared_parameters)
        try:
            import foxglove
            from foxglove.websocket import Capability
        except ImportError:
            raise ConfigError("foxglove-sdk is not installed: pip install "
                              "'rotor_bearing_sim[live]'") from None
        self._fg = foxglove
        self._steered_names = set(p["nodes"])
        self._fg_context = foxglove.Context()
        self._lock = threading.Lock()
        self._subscribers: dict[str, set[int]] = defaultdict(set)  # topic → client ids
        self._channels: dict[str, object] = {}  # topic → foxglove Channel
        self._skipped: set[str] = set()
        self._subs: dict[str, object] = {}  # topic → ROS subscription
        self._forwarded: dict[str, int] = defaultdict(int)
        self._steered: dict[str, dict] = {}  # node → {"get", "set", "list"} clients
        self._ros_services: dict[str, tuple] = {}  # service name → (client, type)
        try:
            self._server = foxglove.start_server(
                name=f"rotor_bearing_sim {self.get_fully_qualified_name()}", host=p["host"],
                port=p["port"], capabilities=[Capability.Parameters, Capability.Services],
                server_listener=self, supported_encodings=[MESSAGE_ENCODING],
                context=self._fg_context, message_backlog_size=p["backlog"])
        except Exception as e:  # the SDK's FoxgloveError: address in use, unknown host
            reason = " ".join(str(e).split())
            raise bad_parameter("port" if "in use" in reason.lower() else "host",
                                p["port"] if "in use" in reason.lower() else p["host"],
                                f"a free port on an address of this machine ({reason})") \
                from None
        self.url = f"ws://{p['host']}:{self._server.port}"
        self._connections = _Connections(self._server.port, p["backlog"])
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._discovery = self.create_timer(DISCOVERY_PERIOD_S, self._discover, clock=steady)
        self._diag_pub = self.create_publisher(DiagnosticArray, interface.DIAGNOSTICS, 10)
        self.create_subscription(ParameterEvent, PARAMETER_EVENTS, self._on_parameter_event, 100)
        self._diag = self.create_timer(DIAGNOSTICS_PERIOD_S, self._on_diagnostics, clock=steady)
        self.get_logger().info(f"Foxglove live view on {self.url} (Foxglove: Open connection → "
                               "Foxglove WebSocket)")
        self._discover()

    # --- discovery (executor thread) -------------------------------------------------------------
    def _discover(self) -> None:
        for topic, _types in self.get_topic_names_and_types():
            if (topic in self._channels or topic in self._skipped
                    or any(token.startswith("_") for token in topic.split("/"))):
                continue  # known, or hidden (as with `ros2 bag record --all`)
            endpoints = [e for e in self.get_publishers_info_by_topic(topic)
                         if e.node_name != self.get_name()
                         or e.node_namespace != self.get_namespace()]
            if endpoints:  # the type and QoS are known once a publisher is there
                self._advertise(topic, endpoints)
        with self._lock:
            wanted = {t for t, clients in self._subscribers.items() if clients}
        for topic in wanted - set(self._subs):
            if topic in self._channels:
                self._subscribe(topic)
        for topic in set(self._subs) - wanted:
            self._unsubscribe(topic)
        self._discover_nodes()

    def _advertise(self, topic: str, endpoints) -> None:
        type_name = sorted({e.topic_type for e in endpoints})[0]
        try:
            schema = topic_schema(type_name)
            message_type(type_name)
        except (SchemaNotFound, LookupError) as e:
            self.get_logger().warning(f"{topic}: not served: {e}")
            self._skipped.add(topic)
            return
        self._channels[topic] = self._fg.Channel(
            topic, message_encoding=MESSAGE_ENCODING, context=self._fg_context,
            schema=self._fg.Schema(name=type_name, encoding=ENCODING, data=schema.encode()))
        self.get_logger().info(f"serving {topic} ({type_name})")

    def _subscribe(self, topic: str) -> None:
        endpoints = self.get_publishers_info_by_topic(topic)
        type_name = self._channels[topic].schema_name()
        offered = offered_qos([e for e in endpoints if e.topic_type == type_name])
        self._subs[topic] = self.create_subscription(
            message_type(type_name), topic, partial(self._forward, self._channels[topic], topic),
            subscription_qos(offered, QUEUE_DEPTH), raw=True)

    def _unsubscribe(self, topic: str) -> None:
        sub = self._subs.pop(topic, None)
        if sub is not None:
            self.destroy_subscription(sub)

    def _forward(self, channel, topic: str, data: bytes) -> None:
        channel.log(data, log_time=self.get_clock().now().nanoseconds)
        self._forwarded[topic] += 1
        self._connections.forwarded += 1

    def _discover_nodes(self) -> None:
        for name, namespace in self.get_node_names_and_namespaces():
            node = namespace.rstrip("/") + "/" + name
            if name not in self._steered_names:
                continue
            services = dict(self.get_service_names_and_types_by_node(name, namespace))
            if node not in self._steered and f"{node}/set_parameters" in services:
                self._steered[node] = {
                    "list": self.create_client(ListParameters, f"{node}/list_parameters"),
                    "get": self.create_client(GetParameters, f"{node}/get_parameters"),
                    "set": self.create_client(SetParameters, f"{node}/set_parameters")}
                self.get_logger().info(f"steering {node}")
            self._add_services(services)  # those discovered since

    def _add_services(self, services) -> None:
        add = []
        for service, types in sorted(services.items()):
            type_name = types[0]
            if type_name in PARAMETER_SERVICE_TYPES or service in self._ros_services:
                continue
            try:
                request, response = service_schemas(type_name)
                srv_class = _service_class(type_name)
            except (SchemaNotFound, LookupError) as e:
                self.get_logger().warning(f"{service}: not offered: {e}")
                continue
            self._ros_services[service] = (self.create_client(srv_class, service), srv_class)
            fg = self._fg
            schemas = [fg.MessageSchema(encoding=MESSAGE_ENCODING, schema=fg.Schema(
                name=f"{type_name}_{part}", encoding=ENCODING, data=text.encode()))
                for part, text in (("Request", request), ("Response", response))]
            add.append(fg.Service(service, handler=self._on_service_call,
                                  schema=fg.ServiceSchema(type_name, request=schemas[0],
                                                          response=schemas[1])))
        if add:
            self._server.add_services(add)

    def _on_parameter_event(self, event: ParameterEvent) -> None:
        """A steered node's parameters changed (from Foxglove, ``ros2 param set`` or another
        node): the new values to the clients subscribed to them."""
        if event.node in self._steered:
            self._server.publish_parameter_values([
                self._foxglove_parameter(parameter_name(event.node, p.name), p.value)
                for p in (*event.new_parameters, *event.changed_parameters)])

    # --- Foxglove listener (the SDK's threads) ---------------------------------------------------
    def on_subscribe(self, client, channel) -> None:
        with self._lock:
            self._subscribers[channel.topic].add(client.id)

    def on_unsubscribe(self, client, channel) -> None:
        with self._lock:
            self._subscribers[channel.topic].discard(client.id)

    def on_parameters_subscribe(self, param_names) -> None:
        """Updates are published from the steered nodes' parameter events."""

    def on_parameters_unsubscribe(self, param_names) -> None:
        """Nothing to release."""

    def on_get_parameters(self, client, param_names, request_id=None):
        """The values of the named parameters (all of every steered node if none is named)."""
        try:
            return self._get(list(param_names))
        except (RuntimeError, TimeoutError) as e:
            self._server.publish_status(str(e), self._fg.StatusLevel.Error)
            return []

    def on_set_parameters(self, client, parameters, request_id=None):
        """Each change through its node's set_parameters; a refusal becomes an error status
        with the node's reason. Returns the values after the change."""
        by_node: dict[str, list] = defaultdict(list)
        refusals = []
        for p in parameters:
            where = split_parameter_name(p.name, tuple(self._steered))
            if where is None:
                refusals.append(f"{p.name}: unknown parameter (not of a steered node: "
                                f"{', '.join(sorted(self._steered)) or 'none found yet'})")
                continue
            by_node[where[0]].append((p.name, where[1], p.get_value()))
        for node, items in by_node.items():
            msgs = []
            for name, parameter, value in items:
                try:
                    msgs.append(RosParameter(parameter, value=_ros_value(value))
                                .to_parameter_msg())
                except (TypeError, ValueError) as e:
                    refusals.append(f"{name}: {e}")
            try:
                res = self._call(self._steered[node]["set"],
                                 SetParameters.Request(parameters=msgs))
            except (RuntimeError, TimeoutError) as e:
                refusals.append(str(e))
                continue
            for msg, result in zip(msgs, res.results):
                if not result.successful:
                    refusals.append(f"{parameter_name(node, msg.name)} refused: "
                                    f"{result.reason}")
        for text in refusals:
            self.get_logger().warning(text)
            self._server.publish_status(text, self._fg.StatusLevel.Error)
        try:
            return self._get([p.name for p in parameters])
        except (RuntimeError, TimeoutError):
            return []

    def _on_service_call(self, request) -> bytes:
        """A Foxglove service call as the ROS service call (CDR in, CDR out); an exception
        becomes the client's service-call failure, with its message."""
        client, srv_class = self._ros_services[request.service_name]
        ros_request = deserialize_message(bytes(request.payload), srv_class.Request)
        return serialize_message(self._call(client, ros_request))

    # --- calls into the steered nodes (the SDK's threads) ----------------------------------------
    def _call(self, client, request):
        """The response of a service call, waited for at most CALL_TIMEOUT_S (the executor
        thread takes it); RuntimeError if the service is gone, TimeoutError if late."""
        if not client.service_is_ready():
            raise RuntimeError(f"{client.srv_name}: service not available")
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _f: done.set())
        if not done.wait(CALL_TIMEOUT_S):
            client.remove_pending_request(future)
            raise TimeoutError(f"{client.srv_name}: no answer within {CALL_TIMEOUT_S:g} s")
        return future.result()

    def _get(self, names: list[str]) -> list:
        """Foxglove parameters of ``names`` (every parameter of every steered node if empty)."""
        wanted: dict[str, list[str]] = defaultdict(list)
        if names:
            for name in names:
                where = split_parameter_name(name, tuple(self._steered))
                if where is not None:
                    wanted[where[0]].append(where[1])
        else:
            for node, clients in list(self._steered.items()):
                listed = self._call(clients["list"], ListParameters.Request())
                wanted[node] = sorted(listed.result.names)
        out = []
        for node, params in wanted.items():
            res = self._call(self._steered[node]["get"], GetParameters.Request(names=params))
            out += [self._foxglove_parameter(parameter_name(node, n), v)
                    for n, v in zip(params, res.values)]
        return out

    def _foxglove_parameter(self, name: str, value):
        """A ROS ParameterValue as a Foxglove parameter (floats typed as floats)."""
        fg = self._fg
        if value.type == RosType.PARAMETER_NOT_SET:
            return fg.Parameter(name)
        v = parameter_value_to_python(value)
        if value.type == RosType.PARAMETER_DOUBLE:
            return fg.Parameter(name, value=float(v), type=fg.ParameterType.Float64)
        if value.type == RosType.PARAMETER_DOUBLE_ARRAY:
            return fg.Parameter(name, value=[float(x) for x in v],
                                type=fg.ParameterType.Float64Array)
        if value.type == RosType.PARAMETER_BYTE_ARRAY:
            return fg.Parameter(name, value=bytes(v), type=fg.ParameterType.ByteArray)
        return fg.Parameter(name, value=list(v) if not isinstance(v, (bool, int, str)) else v)

    # --- diagnostics -----------------------------------------------------------------------------
    def _on_diagnostics(self) -> None:
        with self._lock:
            clients = {c for ids in self._subscribers.values() for c in ids}
            subscribed = sorted(t for t, ids in self._subscribers.items() if ids)
        stalled, dropped = self._connections.update()
        level, message = DiagnosticStatus.OK, f"serving {len(self._channels)} topics on {self.url}"
        if stalled:
            level = DiagnosticStatus.WARN
            message += f"; {stalled} client(s) not keeping up: messages dropped"
        values = {
            "url": self.url,
            "clients": str(len(clients)),
            "connections": str(self._connections.count),
            "topics_served": str(len(self._channels)),
            "topics_subscribed": ", ".join(subscribed) or "none",
            "messages_forwarded": str(self._connections.forwarded),
            "messages_dropped": str(dropped),
            "steered_nodes": ", ".join(sorted(self._steered)) or "none",
        }
        status = DiagnosticStatus(level=level, name=f"{self.get_name()}: server",
                                  message=message, hardware_id=self.get_fully_qualified_name(),
                                  values=[KeyValue(key=k, value=v) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self._diag_pub.publish(msg)

    # --- end -------------------------------------------------------------------------------------
    def stop(self) -> None:
        self._discovery.cancel()
        self._diag.cancel()

    def close(self) -> None:
        self._server.stop()
        self.get_logger().info(f"forwarded {self._connections.forwarded} messages; "
                               f"{self._connections.dropped} dropped for slow clients")


def _service_class(type_name: str) -> type:
    """The Python class of ``pkg/srv/Type``; LookupError if it is not installed."""
    import importlib

    package, _, name = type_name.partition("/srv/")
    try:
        return getattr(importlib.import_module(f"{package}.srv"), name)
    except (ImportError, AttributeError):
        raise LookupError(f"service type {type_name} is not installed") from None


class _Connections:
    """The server's TCP connections as the kernel sees them (Linux ``/proc/net/tcp*``): a
    connection whose send queue stays full from one look to the next belongs to a client that
    does not keep up. foxglove-sdk drops the oldest messages of such a client's outbox without
    saying how many; they are counted here as every message forwarded while the client is
    stalled beyond the ``backlog`` its outbox holds."""

    _LINE = re.compile(r"^\s*\d+:\s+[0-9A-F]+:([0-9A-F]{4})\s+([0-9A-F]+:[0-9A-F]{4})\s+"
                       r"([0-9A-F]{2})\s+([0-9A-F]+):([0-9A-F]+)", re.MULTILINE)
    ESTABLISHED = "01"

    def __init__(self, port: int, backlog: int):
        self.port = port
        self.backlog = backlog
        self.forwarded = 0  # messages handed to the server
        self.dropped = 0
        self.count = 0
        self._queued: dict[str, int] = {}  # peer → send-queue bytes at the last look
        self._since: dict[str, int] = {}  # stalled peer → forwarded when it stalled

    def _send_queues(self) -> dict[str, int]:
        out = {}
        for name in ("/proc/net/tcp", "/proc/net/tcp6"):
            try:
                text = Path(name).read_text()
            except OSError:
                continue
            for local_port, peer, state, tx, _rx in self._LINE.findall(text):
                if int(local_port, 16) == self.port and state == self.ESTABLISHED:
                    out[peer] = int(tx, 16)
        return out

    def update(self) -> tuple[int, int]:
        """(stalled connections, messages dropped since the start)."""
        queues = self._send_queues()
        self.count = len(queues)
        for peer, queued in queues.items():
            stalled = queued > 0 and queued >= self._queued.get(peer, 0) > 0
            if stalled and peer not in self._since:
                self._since[peer] = self.forwarded
            elif not stalled and peer in self._since:
                self._account(peer)
        for peer in set(self._since) - set(queues):  # gone while stalled
            self._account(peer)
        self._queued = queues
        return len(self._since), self.dropped + sum(
            max(0, self.forwarded - n - self.backlog) for n in self._since.values())

    def _account(self, peer: str) -> None:
        self.dropped += max(0, self.forwarded - self._since.pop(peer) - self.backlog)


def main(args=None) -> int:
    return run(NODE_NAME, SpindleLive, args, usage(NODE_NAME, __doc__, PARAMETERS),
               executor=EventsExecutor)


if __name__ == "__main__":
    raise SystemExit(main())
