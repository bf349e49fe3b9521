"""``mcap_recorder``: records topics into MCAP files laid out as rosbag2 (Jazzy) writes them,
so ``ros2 bag info/play``, Foxglove, the mcap CLI and rosbags read them.

Subscribes with ``raw=True`` (the CDR bytes are stored as received) and the QoS the publishers
offer (reliable / transient-local when they all offer it). log_time = receive time on the node
clock (sim time with ``use_sim_time``: up to HOLD_BEFORE_CLOCK messages that arrive before the
first ``/clock`` are held and stamped with its time; beyond that, or at the end, they are written
stamped 0), publish_time = the DDS source timestamp.

    mcap_recorder --ros-args -p output:=run.mcap -p topics:="['*']" -p max_duration:=60.0
    mcap_recorder --ros-args -p preset:=compact     # what the spectra and the monitor use

``preset`` chooses the topics while ``topics`` is left at its default: ``full`` (every topic of
the twin and the condition monitor) or ``compact`` (the same without the high-rate series
``bearing_loads``, ``mass_center/acceleration`` and ``stiffness/samples``, and without
``damping``: about a third of the bytes; ``spindle_fft`` and the monitor's analysis still find
the mass-centre motion, the accelerometers and K^cg at ``publish_rate``).

Services ``~/pause``, ``~/resume``, ``~/split`` (std_srvs/Trigger). SIGINT/SIGTERM: the messages
received until then are written (what keeps arriving is not waited for), the file is closed, a
final log line gives per-topic counts, exit 0. The chunk in progress is written out every
``flush_interval``, so after a SIGKILL every message older than that is readable by a streaming
reader. Exit status 2: a bad parameter or parameters file (one line on stderr).
"""
from __future__ import annotations

from functools import partial

from rclpy.clock import Clock, ClockType
from std_srvs.srv import Trigger

from ..interface import (
    ACCELERATION,
    BEARING_LOADS,
    DAMPING,
    MONITOR_TOPICS,
    STIFFNESS_SAMPLES,
    TWIN_TOPICS,
)
from ..recording.writer import COMPRESSIONS, Recording, default_output
from ..schema import ParamSpec
from .qos import message_type, offered_qos, subscription_qos, type_hash
from .runtime import StoppableNode, bad_parameter, rcl_reason, run, usage

NODE_NAME = "mcap_recorder"
#: the twin's topics (relative: resolved in the recorder's namespace), its inputs and globals,
#: and the condition monitor's
DEFAULT_TOPICS = TWIN_TOPICS + MONITOR_TOPICS
#: the topics of each ``preset`` (used while ``topics`` is at its default, the full list)
PRESETS = {
    "full": DEFAULT_TOPICS,
    "compact": tuple(t for t in DEFAULT_TOPICS
                     if t not in (BEARING_LOADS, ACCELERATION, STIFFNESS_SAMPLES, DAMPING)),
}
ALL_TOPICS = "*"
#: subscription history (messages queued per topic while the recorder is busy)
QUEUE_DEPTH = 1000
#: messages taken from a subscription's queue in one callback
TAKE_BATCH = 256
#: messages held while a sim-time clock has not started (then written stamped 0)
HOLD_BEFORE_CLOCK = 1000
#: how often the ROS graph is searched for the topics to record, s
DISCOVERY_PERIOD_S = 0.1

#: the parameters; every one is read-only (a change needs a restart)
PARAMETERS = (
    ParamSpec("output", str, "", "", "MCAP file (*.mcap; splits continue as <stem>_1.mcap, "
              "...) or bag directory (<dir>/<dir>_0.mcap, ... + metadata.yaml); '' = "
              "./spindle_<UTC time>.mcap"),
    ParamSpec("topics", list, list(DEFAULT_TOPICS), "", "topics to record, relative names in "
              "the node's namespace; ['*'] = every topic discovered; left at this default, "
              "those of the preset", forbid="", noun="topic names"),
    ParamSpec("preset", str, "full", "", "the topics recorded while topics is at its default: "
              "full = the "
              "twin's and the monitor's, compact = without the high-rate bearing-load, "
              "acceleration and K^cg series and D^cg", choices=tuple(PRESETS)),
    ParamSpec("compression", str, "zstd", "", "chunk compression", choices=tuple(COMPRESSIONS)),
    ParamSpec("chunk_size", int, 1 << 20, "bytes", "chunk size before compression", 1, 1 << 30),
    ParamSpec("flush_interval", float, 1.0, "s", "the chunk in progress is written out this "
              "often", 0.0, 3600.0, low_open=True),
    ParamSpec("max_file_size", int, 0, "bytes", "split when a file reaches this size; 0 = no "
              "limit", 0, None),
    ParamSpec("max_duration", float, 0.0, "s", "split when a file spans this much log time; 0 = "
              "no limit", 0.0, 1e9),
)


class McapRecorder(StoppableNode):
    """Records the configured topics into a
    :class:`~rotor_bearing_sim.recording.writer.Recording`."""

    def __init__(self, shared_parameters: frozenset[str] = frozenset(), **node_options):
        """``shared_parameters``: names from a ``/**`` params-file section (unknown ones are
        warned about, not refused); ``node_options`` go to :class:`rclpy.node.Node`."""
        super().__init__(NODE_NAME, **node_options)
        p = self.declare_schema(PARAMETERS, shared_parameters)
        topics = list(p["topics"])
        if tuple(topics) == DEFAULT_TOPICS:
            topics = list(PRESETS[p["preset"]])
        self._all = topics == [ALL_TOPICS]
        try:
            self._wanted = set() if self._all else {self.resolve_topic_name(t) for t in topics}
        except Exception as e:  # rclpy's InvalidTopicNameException and kin
            raise bad_parameter("topics", topics, f"valid topic names ({rcl_reason(e)})") \
                from None
        try:
            self._recording = Recording(p["output"] or default_output(), p["compression"],
                                        p["chunk_size"], p["max_file_size"],
                                        int(p["max_duration"] * 1e9))
        except OSError as e:
            raise bad_parameter("output", p["output"],
                                f"a new file or an empty directory ({e})") from None
        self._recorded = {}
        self._skipped: set[str] = set()
        self._paused = False
        #: with use_sim_time, messages received while the clock still reads 0 (no /clock yet)
        self._before_clock: list[tuple[str, bytes, dict]] = []
        self._hold = True  # until HOLD_BEFORE_CLOCK messages have come without a clock
        steady = Clock(clock_type=ClockType.STEADY_TIME)  # timers run whatever use_sim_time says
        self._discovery = self.create_timer(DISCOVERY_PERIOD_S, self._discover, clock=steady)
        self._failed = False  # a write failed (full disk): nothing more is recorded
        self._flush = self.create_timer(p["flush_interval"],
                                        lambda: self._guarded(self._recording.flush),
                                        clock=steady)
        self.create_service(Trigger, "~/pause", self._on_pause)
        self.create_service(Trigger, "~/resume", self._on_resume)
        self.create_service(Trigger, "~/split", self._on_split)
        self.get_logger().info(
            f"recording {'every topic' if self._all else ', '.join(sorted(self._wanted))} "
            f"into {self._recording.paths[0]}")
        self._discover()

    # --- discovery -------------------------------------------------------------------------------
    def _wants(self, topic: str) -> bool:
        if self._all:  # hidden topics stay out, as with `ros2 bag record --all`
            return not any(token.startswith("_") for token in topic.split("/"))
        return topic in self._wanted

    def _discover(self) -> None:
        for topic, _types in self.get_topic_names_and_types():
            if topic in self._recorded or topic in self._skipped or not self._wants(topic):
                continue
            endpoints = self.get_publishers_info_by_topic(topic)
            if endpoints:  # the QoS to request is only known once a publisher is there
                self._subscribe(topic, endpoints)
        if not self._all and self._wanted <= set(self._recorded) | self._skipped:
            self._discovery.cancel()

    def _subscribe(self, topic: str, endpoints) -> None:
        types = sorted({e.topic_type for e in endpoints})
        if len(types) > 1:
            self.get_logger().warning(f"{topic}: publishers of several types {types}; "
                                      f"recording {types[0]}")
        type_name = types[0]
        try:
            msg_class = message_type(type_name)
        except LookupError as e:
            self.get_logger().warning(f"{topic}: not recorded: {e}")
            self._skipped.add(topic)
            return
        offered = offered_qos([e for e in endpoints if e.topic_type == type_name])
        self._recording.add_topic(topic, type_name, offered, type_hash(endpoints, type_name))
        qos = subscription_qos(offered, QUEUE_DEPTH)
        self._recorded[topic] = self.create_subscription(
            msg_class, topic, partial(self._on_message, topic), qos, raw=True)
        self.get_logger().info(f"recording {topic} ({type_name}, "
                               f"{qos.reliability.name.lower()}, {qos.durability.name.lower()})")

    # --- messages --------------------------------------------------------------------------------
    def _on_message(self, topic: str, data: bytes, info: dict) -> None:
        """Record this message and the ones queued behind it (up to TAKE_BATCH): taking them
        here rather than one per executor cycle is what lets the recorder keep up."""
        self._record(topic, data, info)
        self._take(topic, TAKE_BATCH)

    def _take(self, topic: str, most: int) -> None:
        """Record up to ``most`` messages waiting in the subscription of ``topic``."""
        sub = self._recorded[topic]
        with sub.handle:
            for _ in range(most):
                taken = sub.handle.take_message(sub.msg_type, True)
                if taken is None:
                    break
                self._record(topic, *taken)

    def _record(self, topic: str, data: bytes, info: dict) -> None:
        if self._paused:
            return
        now = self.get_clock().now().nanoseconds
        if now == 0 and self._hold:  # sim time before the first /clock: stamp with its time
            if not self._before_clock:
                self.get_logger().info("use_sim_time: holding messages until /clock starts")
            self._before_clock.append((topic, data, info))
            if len(self._before_clock) < HOLD_BEFORE_CLOCK:
                return
            self.get_logger().warning(f"use_sim_time: no /clock after {HOLD_BEFORE_CLOCK} "
                                      "messages; recording them at log time 0")
            self._hold = False
            self._write_held(now)
            return
        if self._before_clock:
            self._write_held(now)
        self._guarded(self._recording.write, topic, now, info["source_timestamp"], data)

    def _guarded(self, write, *args) -> None:
        """``write(*args)`` unless a write failed before; a failure (OSError: a full disk)
        ends the recording with one error line and exit status 1."""
        if self._failed:
            return
        try:
            write(*args)
        except OSError as e:
            self._failed, self.exit_status, self.finished = True, 1, True
            self.get_logger().error(
                f"recording stopped: cannot write {self._recording.paths[-1]} "
                f"({e.strerror or e}); the messages written before it stay readable")

    def _write_held(self, log_time_ns: int) -> None:
        for topic, data, info in self._before_clock:
            self._guarded(self._recording.write, topic, log_time_ns, info["source_timestamp"],
                          data)
        self._before_clock.clear()

    def _on_pause(self, _request, response):
        response.success, response.message = True, ("already paused" if self._paused
                                                     else "paused")
        self._paused = True
        return response

    def _on_resume(self, _request, response):
        response.success, response.message = True, ("recording" if self._paused
                                                     else "was not paused")
        self._paused = False
        return response

    def _on_split(self, _request, response):
        self._guarded(self._recording.split, self.get_clock().now().nanoseconds)
        path = self._recording.paths[-1]
        response.success = not self._failed
        response.message = str(path) if response.success else "recording stopped (write failed)"
        if response.success:
            self.get_logger().info(f"continuing in {path}")
        return response

    # --- end -------------------------------------------------------------------------------------
    def stop(self) -> None:
        self._discovery.cancel()
        self._flush.cancel()

    def drain(self) -> None:
        """Record what the subscriptions had queued at the stop: at most their depth each, so
        messages that keep arriving are not waited for."""
        for topic in self._recorded:
            self._take(topic, QUEUE_DEPTH)

    def close(self) -> None:
        self._write_held(self.get_clock().now().nanoseconds)  # 0 if /clock never started
        self._guarded(self._recording.close)
        if self._failed:
            self._recording.abandon()
        counts = self._recording.received
        paths = self._recording.paths
        where = str(paths[0]) + (f" (+{len(paths) - 1} split files)" if len(paths) > 1 else "")
        per_topic = ", ".join(f"{t}: {n}" for t, n in sorted(counts.items())) or "no topics"
        self.get_logger().info(f"recorded {sum(counts.values())} messages into {where}; "
                               f"{per_topic}")


def main(args=None) -> int:
    return run(NODE_NAME, McapRecorder, args, usage(NODE_NAME, __doc__, PARAMETERS))


if __name__ == "__main__":
    raise SystemExit(main())
