"""mcap_player: recordings written here (by our writer, and a rosbag2 bag written by
rosbags) replayed by the console script into an independent subscriber, message by message."""
from __future__ import annotations

import os
import signal
import subprocess

import pytest
from geometry_msgs.msg import PoseStamped
from rclpy.qos import DurabilityPolicy, QoSProfile
from rclpy.serialization import serialize_message
from ros_harness import BIN, WAIT_S, float_array, pose, stop_node, wait_until
from rosbags.interfaces import Qos as RosbagsQos
from rosbags.interfaces import QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, String
from test_mcap_recorder import same_cdr

from rotor_bearing_sim.recording.reader import RecordingReader
from rotor_bearing_sim.recording.ros2_mcap import INFINITE_NS, Qos
from rotor_bearing_sim.recording.writer import Recording

pytestmark = pytest.mark.ros

LATCHED_HISTORY = QoSProfile(depth=10, durability=DurabilityPolicy.TRANSIENT_LOCAL)
T0 = 1_700_000_000 * 10**9  # log time of the first message, ns
STEP = 20_000_000  # ns between messages
N = 30
OFFERED = (Qos("unknown", 0, "reliable", "volatile", INFINITE_NS, INFINITE_NS, "automatic",
               INFINITE_NS),)
OFFERED_LATCHED = (Qos("unknown", 0, "reliable", "transient_local", INFINITE_NS, INFINITE_NS,
                       "automatic", INFINITE_NS),)


def make_recording(path) -> dict[str, list[tuple[int, bytes]]]:
    """/a every step, /p every other step, /cfg (transient-local) at steps 0 and 15."""
    rec = Recording(path, compression="lz4", chunk_size=4096)
    rec.add_topic("/a", "std_msgs/msg/Float64MultiArray", OFFERED, "")
    rec.add_topic("/p", "geometry_msgs/msg/PoseStamped", OFFERED, "")
    rec.add_topic("/cfg", "std_msgs/msg/String", OFFERED_LATCHED, "")
    written: dict[str, list[tuple[int, bytes]]] = {"/a": [], "/p": [], "/cfg": []}
    for i in range(N):
        t = T0 + i * STEP
        msgs = {"/a": float_array(i)}
        if i % 2 == 0:
            msgs["/p"] = pose(i)
        if i in (0, 15):
            msgs["/cfg"] = String(data=f"config {i}")
        for topic, msg in msgs.items():
            data = serialize_message(msg)
            rec.write(topic, t, t - 1000, data)
            written[topic].append((t, data))
    rec.close()
    return written


def subscribe_all(probe):
    probe.subscribe(Float64MultiArray, "/a")
    probe.subscribe(PoseStamped, "/p")
    probe.subscribe(String, "/cfg", LATCHED_HISTORY)


def received(probe, topic) -> list[bytes]:
    return [data for _m, data, *_ in probe.received[topic]]


@pytest.mark.realtime
def test_replays_every_message_with_the_recorded_timing(probe, nodes, tmp_path):
    path = tmp_path / "rec.mcap"
    written = make_recording(path)
    subscribe_all(probe)
    rate = 2.0
    proc = nodes.start("mcap_player", "-p", f"input:={path}", "-p", f"rate:={rate}",
                       "-p", "wait_for_subscribers:=1", log=tmp_path / "log.txt")
    assert proc.wait(timeout=WAIT_S) == 0
    log = (tmp_path / "log.txt").read_text()
    assert "Traceback" not in log
    assert "published 47 messages on 3 topics" in log
    for topic, msgs in written.items():
        wait_until(lambda: probe.count(topic) == len(msgs), topic)
        assert same_cdr(received(probe, topic), [d for _t, d in msgs]), topic
    # message k leaves (log_time_k - log_time_0) / rate after the first (never sooner)
    sent = [src for *_m, src, _t in probe.received["/a"]]
    for k, src in enumerate(sent):
        assert src - sent[0] >= k * STEP / rate - 1e6


def test_topic_filter_and_start_offset(probe, nodes, tmp_path):
    """Only /a and /cfg, from 0.3 s in: /cfg's state before that point comes first."""
    path = tmp_path / "rec.mcap"
    written = make_recording(path)
    subscribe_all(probe)
    offset = 0.3
    proc = nodes.start("mcap_player", "-p", f"input:={path}", "-p", "topics:=['/a', 'cfg']",
                       "-p", f"start_offset:={offset}", "-p", "wait_for_subscribers:=1",
                       log=tmp_path / "log.txt")
    assert proc.wait(timeout=WAIT_S) == 0
    start = T0 + int(offset * 1e9)
    expected_a = [d for t, d in written["/a"] if t >= start]
    wait_until(lambda: probe.count("/a") == len(expected_a), "/a")
    wait_until(lambda: probe.count("/cfg") == 2, "/cfg")
    assert same_cdr(received(probe, "/a"), expected_a)
    assert same_cdr(received(probe, "/cfg"), [d for _t, d in written["/cfg"]])
    assert probe.count("/p") == 0


def test_loop_and_clock_until_sigterm(probe, nodes, tmp_path):
    path = tmp_path / "rec.mcap"
    written = make_recording(path)
    subscribe_all(probe)
    probe.subscribe(Clock, "/clock")
    proc = nodes.start("mcap_player", "-p", f"input:={path}", "-p", "loop:=true",
                       "-p", "rate:=4.0", "-p", "clock_frequency:=50.0",
                       "-p", "wait_for_subscribers:=1", log=tmp_path / "log.txt")
    wait_until(lambda: probe.count("/a") >= 2 * N + 1, "a second pass")
    assert stop_node(proc, signal.SIGTERM) == 0
    a = received(probe, "/a")
    assert same_cdr(a[:2 * N], [d for _t, d in written["/a"]] * 2)
    stamps = [m.clock.sec * 10**9 + m.clock.nanosec for m, *_ in probe.received["/clock"]]
    assert len(stamps) > 5
    assert all(T0 <= s <= T0 + N * STEP for s in stamps)


def test_plays_a_rosbag2_bag_directory(probe, nodes, tmp_path):
    """A bag written by another rosbag2 implementation (rosbags, format 9, MCAP storage)."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    infinite = QosTime(sec=9223372036, nsec=854775807)
    qos = RosbagsQos(QosHistory.UNKNOWN, 0, QosReliability.RELIABLE, QosDurability.VOLATILE,
                     infinite, infinite, QosLiveliness.AUTOMATIC, infinite, False)
    bag = tmp_path / "bag"
    expected = []
    with Rosbag2Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/a", "std_msgs/msg/Float64MultiArray", typestore=typestore,
                                     offered_qos_profiles=[qos])
        for i in range(N):
            data = serialize_message(float_array(i))
            writer.write(conn, T0 + i * STEP, data)
            expected.append(data)
    probe.subscribe(Float64MultiArray, "/a")
    proc = nodes.start("mcap_player", "-p", f"input:={bag}", "-p", "rate:=5.0",
                       "-p", "wait_for_subscribers:=1", log=tmp_path / "log.txt")
    assert proc.wait(timeout=WAIT_S) == 0
    wait_until(lambda: probe.count("/a") == N, "/a")
    assert same_cdr(received(probe, "/a"), expected)


def test_missing_input_is_one_line_and_exit_2(tmp_path):
    result = subprocess.run([str(BIN / "mcap_player"), "--ros-args", "-p",
                             f"input:={tmp_path / 'nothing.mcap'}"], capture_output=True,
                            text=True, env=os.environ.copy(), timeout=WAIT_S)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mcap_player: error: parameter 'input'")


def test_reads_a_file_its_recorder_never_closed(tmp_path):
    """A recorder killed after a flush leaves no summary: what was flushed is still played."""
    path = tmp_path / "rec.mcap"
    rec = Recording(path, compression="zstd")
    rec.add_topic("/a", "std_msgs/msg/Float64MultiArray", OFFERED, "")
    data = [serialize_message(float_array(i)) for i in range(20)]
    for i, d in enumerate(data[:15]):
        rec.write("/a", T0 + i * STEP, T0, d)
    rec.flush()
    for i, d in enumerate(data[15:], start=15):
        rec.write("/a", T0 + i * STEP, T0, d)  # in the chunk in progress: lost with the process
    killed = tmp_path / "killed.mcap"
    killed.write_bytes(path.read_bytes())
    rec.close()
    reader = RecordingReader(killed)
    assert reader.topics["/a"].type == "std_msgs/msg/Float64MultiArray"
    assert reader.topics["/a"].offered_qos == OFFERED
    assert [m for _t, _topic, m in reader.messages()] == data[:15]
    assert [t for t, *_ in RecordingReader(path).messages(start_ns=T0 + 10 * STEP)] == [
        T0 + i * STEP for i in range(10, 20)]
