"""How fast the nodes stop. spindle_sim and mcap_player wait for reliable subscribers to
acknowledge the last messages, but a subscriber whose process was killed stays matched for its
participant's lease (Fast DDS: 20 s): SIGTERM must still end them with status 0 within 5 s
(``ros2 launch`` escalates after 5 s). mcap_recorder writes what arrived before SIGINT and does
not wait for what keeps arriving. The figures are printed (``pytest -s``)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from ros_harness import Nodes, float_array, wait_until

from rotor_bearing_sim import interface
from rotor_bearing_sim.nodes import qos
from rotor_bearing_sim.recording.ros2_mcap import INFINITE_NS, Qos
from rotor_bearing_sim.recording.writer import Recording

pytestmark = pytest.mark.ros

WAIT_S = 20.0
HARD_LIMIT_S = 5.0  # ros2 launch sends SIGKILL 5 s after SIGTERM
#: a reliable subscriber that says "got" at its first message and never exits by itself
SUBSCRIBER = """
import sys, rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64MultiArray
rclpy.init()
node = rclpy.create_node("doomed_subscriber")
got = []
def on_message(_msg):
    if not got:
        print("got", flush=True)
    got.append(1)
for topic in sys.argv[1:]:
    node.create_subscription(Float64MultiArray, topic, on_message,
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
rclpy.spin(node)
"""


def _kill_subscriber_then_stop(node: subprocess.Popen, topics: list[str]) -> float:
    """Start a subscriber of ``topics``, wait for its first message, SIGKILL it, let the node
    publish on (so the dead reader has unacknowledged messages), SIGTERM the node; the seconds
    until it exited."""
    sub = subprocess.Popen([sys.executable, "-c", SUBSCRIBER, *topics], stdout=subprocess.PIPE,
                           text=True, env=os.environ.copy())
    try:
        assert sub.stdout.readline().strip() == "got"
    finally:
        sub.kill()
        sub.wait()
    time.sleep(0.5)  # the scenario, not a wait for a condition: messages the dead reader owes
    assert node.poll() is None
    start = time.monotonic()
    node.send_signal(signal.SIGTERM)
    node.wait(timeout=WAIT_S)
    return time.monotonic() - start


@pytest.fixture
def started():
    n = Nodes()
    yield n
    n.kill_all()


def test_twin_stops_in_time_after_its_subscriber_was_killed(started, tmp_path):
    log = tmp_path / "twin.log"
    twin = started.start("spindle_sim", "-p", "stiffness_decimation:=0", log=log)
    elapsed = _kill_subscriber_then_stop(twin, [interface.POSE, interface.BEARING_LOADS])
    err = log.read_text()
    print(f"\nspindle_sim: exit {elapsed:.2f} s after SIGTERM, its subscriber killed")
    assert twin.returncode == 0 and "Traceback" not in err, err
    assert elapsed < HARD_LIMIT_S, err


def test_player_stops_in_time_after_its_subscriber_was_killed(started, tmp_path):
    path = tmp_path / "long.mcap"
    offered = (Qos("unknown", 0, "reliable", "volatile", INFINITE_NS, INFINITE_NS, "automatic",
                   INFINITE_NS),)
    rec = Recording(path, compression="zstd")
    rec.add_topic("/a", "std_msgs/msg/Float64MultiArray", offered, "")
    t0 = 1_700_000_000 * 10**9
    for i in range(600):  # 60 s at 10 Hz
        rec.write("/a", t0 + i * 100_000_000, t0, serialize_message(float_array(i)))
    rec.close()
    log = tmp_path / "player.log"
    player = started.start("mcap_player", "-p", f"input:={path}", log=log)
    elapsed = _kill_subscriber_then_stop(player, ["/a"])
    err = log.read_text()
    print(f"\nmcap_player: exit {elapsed:.2f} s after SIGTERM, its subscriber killed")
    assert player.returncode == 0 and "Traceback" not in err, err
    assert elapsed < HARD_LIMIT_S, err


def test_recorder_stops_at_the_signal_while_the_twin_publishes(started, tmp_path):
    """What arrived before SIGINT is written; nothing logged later than a bounded flush after
    it (formerly 2 s: the drain waited for a silence that never came)."""
    out = tmp_path / "run.mcap"
    started.start("spindle_sim", log=tmp_path / "twin.log")
    log = tmp_path / "recorder.log"
    recorder = started.start("mcap_recorder", "-p", f"output:={out}", "-p",
                           "flush_interval:=0.1", log=log)
    wait_until(lambda: out.exists() and out.stat().st_size > 200_000, "recorded messages",
               timeout=WAIT_S)
    signalled, start = time.time(), time.monotonic()
    recorder.send_signal(signal.SIGINT)
    assert recorder.wait(timeout=WAIT_S) == 0, log.read_text()
    exited = time.monotonic() - start
    with open(out, "rb") as f:
        last = max(m.log_time for _s, _c, m in make_reader(f).iter_messages()) * 1e-9
    print(f"\nmcap_recorder: last message logged {last - signalled:+.3f} s after SIGINT, "
          f"exit after {exited:.2f} s")
    assert last - signalled <= 0.5, log.read_text()
    assert exited < 1.5, log.read_text()


def test_heartbeat_profile_only_when_the_user_has_none(monkeypatch, tmp_path):
    for variable in qos.PROFILE_VARIABLES:
        monkeypatch.delenv(variable, raising=False)
    monkeypatch.delenv("RMW_IMPLEMENTATION", raising=False)
    monkeypatch.chdir(tmp_path)
    assert qos.use_fast_heartbeats()
    path = os.environ[qos.PROFILE_VARIABLES[0]]
    assert "<heartbeatPeriod>" in open(path).read()
    qos.forget_fast_heartbeats()
    assert qos.PROFILE_VARIABLES[0] not in os.environ and not os.path.exists(path)
    monkeypatch.setenv(qos.PROFILE_VARIABLES[1], "mine.xml")
    assert not qos.use_fast_heartbeats()
    assert os.environ.get(qos.PROFILE_VARIABLES[0]) is None
