"""mcap_recorder: synthetic publishers in this process, the console script in a
subprocess, and every recorded message decoded by independent readers (rosbags, mcap_ros2)
and compared with what an independent subscriber saw."""
from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Wrench
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory
from rclpy.duration import Duration
from ros_harness import BIN, LATCHED, RELIABLE, WAIT_S, float_array, pose, stop_node, wait_until
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as Rosbag2Reader
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, String

from rotor_bearing_sim.recording import ros2_mcap

pytestmark = pytest.mark.ros


def streamed_topics(path: Path) -> list[str]:
    """Topics of the messages a streaming reader finds in a file still being written."""
    topics, channels = [], {}
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f).records:
                if isinstance(record, Channel):
                    channels[record.id] = record.topic
                elif isinstance(record, Message):
                    topics.append(channels[record.channel_id])
        except McapError:  # the end the recorder has not written yet
            pass
    return topics


def wait_matched(publishers, count: int = 2) -> None:
    """Until each publisher has ``count`` subscribers (the probe's and the node under test)."""
    for pub in publishers:
        wait_until(lambda: pub.get_subscription_count() >= count,
                   f"{pub.topic_name} subscribers")


def plain(value):
    """A message of any of the three libraries (rclpy, rosbags, mcap_ros2) as nested lists and
    numbers, so that they compare equal field by field."""
    if hasattr(value, "get_fields_and_field_types"):
        names = list(value.get_fields_and_field_types())
    elif dataclasses.is_dataclass(value):
        names = [f.name for f in dataclasses.fields(value)  # constants are not fields
                 if not str(f.type).startswith("ClassVar")]
    elif hasattr(value, "__slots__") and not isinstance(value, (str, bytes)):
        names = list(value.__slots__)
    else:
        names = None
    if names is not None:
        return {n: plain(getattr(value, n)) for n in names}
    if isinstance(value, bytes):  # rclpy's `byte` is bytes of length 1; the others' an int
        return value[0] if len(value) == 1 else list(value)
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if hasattr(value, "tolist"):
        return value.tolist()
    return [plain(v) for v in value]


def decode_all(path: Path) -> dict:
    """topic -> [(plain message, log_time, publish_time, CDR bytes)] decoded by rosbags and
    mcap_ros2, after checking that both decode every message the same."""
    with AnyReader([path]) as reader:
        by_rosbags = {}
        for conn, log_time, raw in reader.messages():
            by_rosbags.setdefault(conn.topic, []).append(
                plain(reader.deserialize(raw, conn.msgtype)))
    by_mcap_ros2 = {}
    with open(path, "rb") as f:
        for _schema, channel, message, decoded in make_reader(
                f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                    log_time_order=False):
            by_mcap_ros2.setdefault(channel.topic, []).append(
                (plain(decoded), message.log_time, message.publish_time, message.data))
    assert set(by_rosbags) == set(by_mcap_ros2)
    for topic, msgs in by_mcap_ros2.items():
        assert [m[0] for m in msgs] == by_rosbags[topic], topic
    return by_mcap_ros2


def same_cdr(recorded: list[bytes], received: list[bytes]) -> bool:
    """The same CDR messages, byte for byte, but for the end padding (up to 3 zero bytes) that
    DDS adds on some transports and not on others."""
    def same(a: bytes, b: bytes) -> bool:
        a, b = sorted((a, b), key=len)
        return b[:len(a)] == a and len(b) - len(a) < 4 and not any(b[len(a):])
    return len(recorded) == len(received) and all(map(same, recorded, received))


def wrench(i: int) -> Wrench:
    m = Wrench()
    m.force.x, m.torque.z = float(i), -0.5 * i
    return m


def diagnostics(i: int) -> DiagnosticArray:
    m = DiagnosticArray()
    m.status = [DiagnosticStatus(level=DiagnosticStatus.OK, name="spindle_sim",
                                 message=f"ok {i}", values=[KeyValue(key="rtf", value="1.0")])]
    return m


def clock(i: int) -> Clock:
    return Clock(clock=Time(sec=100 + i))


# --- tests ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_records_default_topics_in_rosbag2_layout(probe, nodes, tmp_path, sig):
    """Default topics in the recorder's namespace, a transient-local topic published before the
    recorder starts, a topic not asked for; every message decoded by both readers equals what
    the independent subscriber saw; counts in the final log line; exit 0."""
    ns = "/twin"
    streams = {  # topic -> (type, message factory, qos)
        f"{ns}/mass_center/pose": (Float64MultiArray, float_array, RELIABLE),
        f"{ns}/mass_center/pose_stamped": (PoseStamped, pose, RELIABLE),
        f"{ns}/cutting_force": (Wrench, wrench, RELIABLE),
        "/diagnostics": (DiagnosticArray, diagnostics, RELIABLE),
        "/clock": (Clock, clock, RELIABLE),
    }
    config_topic = f"{ns}/spindle_config"
    pubs = {}
    for topic, (msg_type, _make, qos) in streams.items():
        pubs[topic] = probe.publisher(msg_type, topic, qos)
        probe.subscribe(msg_type, topic, qos)
    probe.subscribe(String, config_topic, LATCHED)
    config_pub = probe.publisher(String, config_topic, LATCHED)
    config_pub.publish(String(data="speed_rpm: 1000.0\n"))
    other = probe.publisher(String, f"{ns}/not_recorded")
    wait_until(lambda: probe.count(config_topic) == 1, "the latched config")

    out = tmp_path / "run.mcap"
    proc = nodes.start("mcap_recorder", "-r", f"__ns:={ns}", "-p", f"output:={out}",
                      log=tmp_path / "log.txt")
    wait_matched([*pubs.values(), config_pub])
    n = 30
    for i in range(n):
        for topic, (_t, make, _q) in streams.items():
            pubs[topic].publish(make(i))
        other.publish(String(data="x"))
    wait_until(lambda: all(probe.count(t) == n for t in streams), "the probe's messages")
    for pub in pubs.values():
        assert pub.wait_for_all_acked(Duration(seconds=WAIT_S))
    assert stop_node(proc, sig) == 0
    log = (tmp_path / "log.txt").read_text()
    assert "Traceback" not in log
    final = log.strip().splitlines()[-1]
    for topic in streams:
        assert f"{topic}: {n}" in final
    assert f"{config_topic}: 1" in final

    decoded = decode_all(out)
    expected = dict(probe.received)
    assert set(decoded) == set(expected)  # ... and not /twin/not_recorded
    for topic, seen in expected.items():
        got = decoded[topic]
        assert [m[0] for m in got] == [plain(m) for m, *_ in seen], topic
        assert same_cdr([m[3] for m in got], [data for _m, data, *_ in seen]), topic
        assert [m[2] for m in got] == [src for _m, _d, src, _t in seen], topic  # publish_time
        assert all(m[1] >= m[2] for m in got), topic  # log_time = receive time

    with open(out, "rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        names = sorted(s.name for s in summary.schemas.values())
        assert names == sorted({"std_msgs/msg/Float64MultiArray", "geometry_msgs/msg/PoseStamped",
                                "geometry_msgs/msg/Wrench", "diagnostic_msgs/msg/DiagnosticArray",
                                "rosgraph_msgs/msg/Clock", "std_msgs/msg/String"})
        for schema in summary.schemas.values():
            assert schema.encoding == "ros2msg"
            assert schema.data.decode() == ros2_mcap.message_definition(schema.name)[1]
        pose_def = next(s for s in summary.schemas.values()
                        if s.name == "geometry_msgs/msg/PoseStamped").data.decode()
        assert "\n" + "=" * 80 + "\nMSG: std_msgs/Header\n" in pose_def
        for channel in summary.channels.values():
            assert channel.message_encoding == "cdr"
            schema = summary.schemas[channel.schema_id]
            infos = probe.node.get_publishers_info_by_topic(channel.topic)
            assert channel.metadata["topic_type_hash"] == str(infos[0].topic_type_hash)
            qos = ros2_mcap.parse_qos_profiles(channel.metadata["offered_qos_profiles"])
            assert len(qos) == 1 and qos[0].reliability == "reliable", channel.topic
            assert qos[0].durability == ("transient_local" if channel.topic == config_topic
                                         else "volatile")
            assert schema.name == infos[0].topic_type
        meta = next(reader.iter_metadata())
        assert meta.name == "rosbag2" and "version: 9" in meta.metadata["serialized_metadata"]
    with Rosbag2Reader(out) as bag:  # the bare file as a bag
        assert bag.message_count == n * len(streams) + 1


def test_compact_preset_leaves_out_the_high_rate_series(probe, nodes, tmp_path):
    """preset:=compact records the mass-centre motion and the accelerometers, not the bearing
    loads, the accelerations, the K^cg series or D^cg (an independent reader's view)."""
    ns = "/twin"
    kept, dropped = ("mass_center/pose", "accelerometers"), (
        "bearing_loads", "mass_center/acceleration", "stiffness/samples", "damping")
    pubs = [probe.publisher(Float64MultiArray, f"{ns}/{t}", RELIABLE) for t in kept + dropped]
    out = tmp_path / "run.mcap"
    proc = nodes.start("mcap_recorder", "-r", f"__ns:={ns}", "-p", f"output:={out}",
                       "-p", "preset:=compact", log=tmp_path / "log.txt")
    wait_until(lambda: all(p.get_subscription_count() >= 1 for p in pubs[:len(kept)]),
               "the recorder's subscriptions")
    for i in range(5):
        for pub in pubs:
            pub.publish(float_array(i))
    for pub in pubs[:len(kept)]:
        assert pub.wait_for_all_acked(Duration(seconds=WAIT_S))
    assert stop_node(proc, signal.SIGINT) == 0
    assert all(p.get_subscription_count() == 0 for p in pubs[len(kept):])
    assert sorted(decode_all(out)) == sorted(f"{ns}/{t}" for t in kept)


def test_sigkill_leaves_every_message_older_than_flush_interval(probe, nodes, tmp_path):
    topic, flush = "/stream", 0.3
    pub = probe.publisher(Float64MultiArray, topic)
    probe.subscribe(Float64MultiArray, topic)
    out = tmp_path / "killed.mcap"
    proc = nodes.start("mcap_recorder", "-p", f"output:={out}", "-p", f"topics:=['{topic}']",
                      "-p", f"flush_interval:={flush}", log=tmp_path / "log.txt")
    wait_matched([pub])
    for i in range(150):  # ~1.5 s at 100 Hz
        pub.publish(float_array(i))
        time.sleep(0.01)
    killed_at = time.monotonic()
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=WAIT_S)

    recorded = []
    with open(out, "rb") as f:
        try:
            for record in StreamReader(f).records:
                if isinstance(record, Message):
                    recorded.append(record.data)
        except McapError:  # the end the recorder never finished
            pass
    # older than flush_interval, with 0.5 s for the recorder to have taken the message
    old = [data for _m, data, _s, t in probe.received[topic] if t < killed_at - flush - 0.5]
    assert len(old) > 50
    assert same_cdr(recorded[:len(old)], old)


def test_split_by_size_into_a_bag_directory(probe, nodes, tmp_path):
    """Directory output: numbered files, metadata.yaml; no file (but the last) stops short of
    max_file_size or runs past it by more than a message; each file starts with the latched
    config; rosbags reads the directory as one bag."""
    topic, config_topic, n, limit = "/data", "/spindle_config", 300, 16384
    pub = probe.publisher(Float64MultiArray, topic)
    probe.subscribe(Float64MultiArray, topic)
    config_pub = probe.publisher(String, config_topic, LATCHED)
    config_pub.publish(String(data="config"))
    bag = tmp_path / "bag"
    proc = nodes.start("mcap_recorder", "-p", f"output:={bag}",
                      "-p", f"topics:=['{topic}', '{config_topic}']", "-p", "compression:=none",
                      "-p", f"max_file_size:={limit}", "-p", "chunk_size:=4096",
                      "-p", "flush_interval:=0.1", log=tmp_path / "log.txt")
    wait_matched([pub])
    wait_until(lambda: config_topic in streamed_topics(bag / "bag_0.mcap"), "the config")
    for i in range(n):
        pub.publish(float_array(i))
    wait_until(lambda: probe.count(topic) == n, "the probe's messages")
    assert pub.wait_for_all_acked(Duration(seconds=WAIT_S))
    assert stop_node(proc) == 0

    files = sorted(bag.glob("*.mcap"), key=lambda p: int(p.stem.rsplit("_", 1)[1]))
    assert [p.name for p in files] == [f"bag_{i}.mcap" for i in range(len(files))]
    assert len(files) >= 3
    message_size = len(probe.received[topic][0][1]) + 47  # + record and index overhead
    for p in files[:-1]:
        assert limit <= p.stat().st_size <= limit + message_size + 8192  # + summary
    data = []
    for p in files:
        decoded = decode_all(p)
        assert [m[0]["data"] for m in decoded[config_topic]] == ["config"]
        data += decoded[topic]
    assert same_cdr([m[3] for m in data], [d for _m, d, *_ in probe.received[topic]])
    with AnyReader([bag]) as reader:
        assert sum(1 for c, *_ in reader.messages() if c.topic == topic) == n
    with Rosbag2Reader(bag) as reader:
        assert reader.message_count == n + len(files)


def test_split_by_duration_and_sim_time_log_times(probe, nodes, tmp_path):
    """With use_sim_time, log times come from /clock; files span less than max_duration."""
    topic, max_duration = "/data", 0.5
    pub = probe.publisher(Float64MultiArray, topic)
    probe.subscribe(Float64MultiArray, topic)
    clock_pub = probe.publisher(Clock, "/clock")
    out = tmp_path / "sim.mcap"
    proc = nodes.start("mcap_recorder", "-p", f"output:={out}", "-p", f"topics:=['{topic}']",
                      "-p", f"max_duration:={max_duration}", "-p", "use_sim_time:=true",
                      log=tmp_path / "log.txt")
    wait_matched([pub])
    wait_until(lambda: clock_pub.get_subscription_count() >= 1, "the recorder's time source")
    sim_start = 1000 * 10**9
    for _ in range(20):  # the clock is there before the first message
        clock_pub.publish(Clock(clock=Time(sec=1000)))
        time.sleep(0.01)
    for i in range(100):  # sim time runs 0.02 s per step; one message each step
        clock_pub.publish(Clock(clock=Time(sec=1000, nanosec=i * 20_000_000)))
        time.sleep(0.005)
        pub.publish(float_array(i))
        time.sleep(0.005)
    wait_until(lambda: probe.count(topic) == 100, "the probe's messages")
    assert pub.wait_for_all_acked(Duration(seconds=WAIT_S))
    assert stop_node(proc) == 0

    files = [out] + sorted(tmp_path.glob("sim_*.mcap"), key=lambda p: int(p.stem.split("_")[1]))
    assert len(files) >= 3
    total = 0
    for p in files:
        with open(p, "rb") as f:
            stats = make_reader(f).get_summary().statistics
        assert stats.message_end_time - stats.message_start_time < max_duration * 1e9
        assert sim_start <= stats.message_start_time < sim_start + 2 * 10**9  # sim, not wall
        total += stats.message_count
    assert total == 100


def test_sim_time_messages_before_the_first_clock_take_its_time(probe, nodes, tmp_path):
    """With use_sim_time, a message that arrives before any /clock is held, then stamped with
    the first clock time (not 0), and none is lost."""
    topic = "/data"
    pub = probe.publisher(Float64MultiArray, topic)
    probe.subscribe(Float64MultiArray, topic)
    clock_pub = probe.publisher(Clock, "/clock")
    out = tmp_path / "early.mcap"
    proc = nodes.start("mcap_recorder", "-p", f"output:={out}", "-p", f"topics:=['{topic}']",
                      "-p", "use_sim_time:=true", log=tmp_path / "log.txt")
    wait_matched([pub])
    wait_until(lambda: clock_pub.get_subscription_count() >= 1, "the recorder's time source")
    for i in range(3):
        pub.publish(float_array(i))
    assert pub.wait_for_all_acked(Duration(seconds=WAIT_S))
    log = tmp_path / "log.txt"
    wait_until(lambda: "holding messages until /clock starts" in log.read_text(),
               "the recorder holding the messages taken while its clock reads 0")
    sim_start = 500 * 10**9
    clock_pub.publish(Clock(clock=Time(sec=500)))
    assert clock_pub.wait_for_all_acked(Duration(seconds=WAIT_S))
    time.sleep(0.3)  # the recorder's time source takes the clock (no sign of it to wait on)
    pub.publish(float_array(3))
    assert pub.wait_for_all_acked(Duration(seconds=WAIT_S))
    assert stop_node(proc) == 0
    times = [log_time for _m, log_time, *_ in decode_all(out)[topic]]
    assert len(times) == 4 and all(t >= sim_start for t in times), times


def test_sim_time_without_a_clock_records_at_log_time_0(probe, nodes, tmp_path):
    """With use_sim_time and no /clock at all, the held messages are bounded: past
    HOLD_BEFORE_CLOCK they are written at log time 0, with a warning; none is lost."""
    from rotor_bearing_sim.nodes.mcap_recorder import HOLD_BEFORE_CLOCK
    topic, n = "/data", HOLD_BEFORE_CLOCK + 50
    pub = probe.publisher(Float64MultiArray, topic)
    out = tmp_path / "noclock.mcap"
    proc = nodes.start("mcap_recorder", "-p", f"output:={out}", "-p", f"topics:=['{topic}']",
                      "-p", "use_sim_time:=true", log=tmp_path / "log.txt")
    wait_matched([pub], count=1)
    for i in range(n):
        pub.publish(float_array(i))
    assert pub.wait_for_all_acked(Duration(seconds=WAIT_S))
    log = tmp_path / "log.txt"
    wait_until(lambda: f"no /clock after {HOLD_BEFORE_CLOCK} messages" in log.read_text(),
               "the warning")
    assert stop_node(proc) == 0
    times = [log_time for _m, log_time, *_ in decode_all(out)[topic]]
    assert len(times) == n and set(times) == {0}


def test_pause_resume_split_services_and_all_topics(probe, nodes, tmp_path):
    """topics ['*'] picks up topics that appear after the start; messages while paused are not
    recorded; ~/split continues in <stem>_1.mcap."""
    out = tmp_path / "all.mcap"
    proc = nodes.start("mcap_recorder", "-p", f"output:={out}", "-p", "topics:=['*']",
                      log=tmp_path / "log.txt")
    names = ["/late/a", "/late/b", "/late/c"]
    pubs = [probe.publisher(String, t) for t in names]
    wait_matched(pubs, count=1)

    def publish(tag):  # one message per topic: taken before a later service request
        for pub in pubs:
            pub.publish(String(data=tag))
        for pub in pubs:
            assert pub.wait_for_all_acked(Duration(seconds=WAIT_S))

    assert probe.call("/mcap_recorder/pause").success
    publish("paused")
    assert probe.call("/mcap_recorder/resume").success
    publish("first")
    assert probe.call("/mcap_recorder/split").message.endswith("all_1.mcap")
    publish("second")
    assert stop_node(proc) == 0

    for path, tag in ((out, "first"), (tmp_path / "all_1.mcap", "second")):
        decoded = decode_all(path)
        for topic in names:
            assert [m[0]["data"] for m in decoded[topic]] == [tag], (path.name, topic)


def test_bad_parameter_is_one_line_and_exit_2(tmp_path):
    result = subprocess.run([str(BIN / "mcap_recorder"), "--ros-args", "-p",
                             "compression:=gzip"], capture_output=True, text=True,
                            env=os.environ.copy(), timeout=WAIT_S, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "mcap_recorder: error: parameter 'compression' = 'gzip': must be one of zstd, lz4, none"]
    assert not list(tmp_path.iterdir())
