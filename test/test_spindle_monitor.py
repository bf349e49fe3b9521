"""spindle_monitor end to end, every node in its own process: a faulty run of the twin
recorded and replayed into the monitor gives the same statuses; the CWRU records published at
their own rate, the bearing given by parameters → the outer race in 130.mat, no ERROR (at most
one WARN) in 97.mat (48 kHz); bad input from a test publisher → a WARN naming it, and
recovery. The helpers here (Session, the relayed spindle_config) serve
test_spindle_monitor_twin.py too."""
from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Wrench
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from real_data import CWRU, CWRU_ORDERS, needs_cwru
from ros_harness import LATCHED, Nodes, Probe, stop_node, wait_until
from std_msgs.msg import Float64MultiArray, String

from rotor_bearing_sim import interface

pytestmark = [pytest.mark.ros, pytest.mark.slow]

WINDOW_S, UPDATE_S = 2.0, 1.0
#: the issue's latency, and what DDS delivery and a shared machine's scheduling add to it
LATENCY_S, SLACK_S = WINDOW_S + 2 * UPDATE_S, 1.5
#: the twin's start: longer with a cold compiled-kernel cache (a changed kernel) on a busy machine
STARTUP_S = 180.0
FAULTY = ("WARN", "ERROR")


class Session:
    """The probe: the monitor's statuses as they come, the cutting-force publisher, and calls
    of a node's parameter service."""

    def __init__(self, probe: Probe):
        self.probe = probe
        self._lock = threading.Lock()
        self.statuses: list[tuple[float, str, str, str, dict]] = []  # time, bearing, ...
        probe.node.create_subscription(DiagnosticArray, interface.DIAGNOSTICS, self._on_diag, 50)
        self.wrench = probe.publisher(Wrench, interface.CUTTING_FORCE)

    def _on_diag(self, msg: DiagnosticArray) -> None:
        now = time.monotonic()
        with self._lock:
            for s in msg.status:
                if s.name.startswith("spindle_monitor"):
                    level = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}[int.from_bytes(
                        s.level, "little") if isinstance(s.level, bytes) else s.level]
                    self.statuses.append((now, s.name.rpartition(": ")[2], level, s.message,
                                          {kv.key: kv.value for kv in s.values}))

    def since(self, start: float, bearing: str | None = None) -> list[tuple]:
        with self._lock:
            return [s for s in self.statuses if s[0] >= start
                    and (bearing is None or s[1] == bearing)]

    def wait_for(self, bearing: str, predicate, what: str, start: float,
                 timeout: float = 30.0) -> tuple:
        """The first status of ``bearing`` after ``start`` that satisfies ``predicate``."""
        found: list[tuple] = []

        def seen() -> bool:
            found[:] = [s for s in self.since(start, bearing) if predicate(s)]
            return bool(found)
        wait_until(seen, f"{bearing}: {what}", timeout)
        return found[0]

    def set_parameters(self, node: str, **values) -> None:
        client = self.probe.node.create_client(SetParameters, f"/{node}/set_parameters")
        assert client.wait_for_service(timeout_sec=30.0)
        request = SetParameters.Request(parameters=[
            Parameter(name, value=value).to_parameter_msg() for name, value in values.items()])
        future = client.call_async(request)
        wait_until(future.done, f"{node}/set_parameters")
        assert all(r.successful for r in future.result().results), future.result()
        self.probe.node.destroy_client(client)


def naming(part: str):
    return lambda s: s[2] in FAULTY and part in s[3]


def is_ok(s) -> bool:
    return s[2] == "OK"


def monitor_args(*extra: str) -> list[str]:
    return ["-p", f"window_s:={WINDOW_S}", "-p", f"update_period:={UPDATE_S}", *extra]


# --- replay ----------------------------------------------------------------------------------
def test_a_replayed_faulty_run_gives_the_same_statuses(tmp_path):
    probe, nodes = Probe(), Nodes()
    session = Session(probe)
    bag = tmp_path / "faulty.mcap"
    try:
        twin = nodes.start("spindle_sim", "-p", "bearings.left.faults.ball.depth:=2e-5",
                           log=tmp_path / "twin.log")
        recorder = nodes.start("mcap_recorder", "-p", f"output:={bag}", "-p",
                               f"topics:=['{interface.ACCELEROMETERS}', '{interface.CONFIG}']",
                               log=tmp_path / "recorder.log")
        live = nodes.start("spindle_monitor", *monitor_args(),
                           log=tmp_path / "live.log")
        start = time.monotonic()
        session.wait_for("left", lambda s: s[2] != "STALE", "a live assessment", start,
                         STARTUP_S)
        wait_until(lambda: len([s for s in session.since(start, "left")
                                if s[2] != "STALE"]) >= 6, "six live assessments")
        for proc in (live, recorder, twin):
            assert stop_node(proc) == 0
        live_statuses = [s for s in session.since(start) if s[2] != "STALE"]
        replay_start = time.monotonic()
        nodes.start("spindle_monitor", *monitor_args(),
                    log=tmp_path / "replay.log")
        # the replay starts once the monitor is up (it reports waiting for a spindle_config)
        session.wait_for("spindle_monitor", lambda s: True, "the replay monitor", replay_start,
                         STARTUP_S)
        player = nodes.start("mcap_player", "-p", f"input:={bag}", log=tmp_path / "player.log")
        assert player.wait(timeout=60.0) == 0
        replayed = [s for s in session.since(replay_start) if s[2] != "STALE"]
    finally:
        nodes.kill_all()
        probe.close()
    for name, statuses in (("live", live_statuses), ("replayed", replayed)):
        print(name, [f"{s[2]} {s[3]}" for s in statuses if s[1] == "left"])

    def worst(statuses, bearing):
        levels = [s for s in statuses if s[1] == bearing]
        assert levels, bearing
        top = max(levels, key=lambda s: FAULTY.index(s[2]) + 1 if s[2] in FAULTY else 0)
        return top[2], top[3].split(" (")[0]
    assert worst(replayed, "left") == worst(live_statuses, "left")
    assert worst(live_statuses, "left")[0] in FAULTY and "ball" in worst(live_statuses,
                                                                         "left")[1]


# --- the CWRU records ------------------------------------------------------------------------
def cwru(number: int):
    from scipy.io import loadmat

    data = loadmat(CWRU / f"{number}.mat")
    key = f"X{number:03d}"
    return (data[f"{key}_DE_time"][:, 0], 48000.0 if number == 97 else 12000.0,
            float(data[f"{key}RPM"].item()))


def publish_record(probe: Probe, topic: str, x: np.ndarray, fs: float,
                   stop: threading.Event) -> threading.Thread:
    """Publish ``x`` as a sample array (columns t,de) at its own rate, 10 blocks a second."""
    pub = probe.publisher(Float64MultiArray, topic)
    block = int(fs / 10)

    def run():
        begin = time.monotonic()
        for k in range(x.size // block):
            if stop.is_set():
                return
            i = np.arange(k * block, (k + 1) * block)
            pub.publish(interface.sample_array("t,de", np.column_stack((i / fs, x[i]))))
            time.sleep(max(0.0, begin + (k + 1) * 0.1 - time.monotonic()))
    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread


@needs_cwru
@pytest.mark.parametrize("number", [130, 97])
def test_cwru_record_through_the_node(number, tmp_path):
    x, fs, rpm = cwru(number)
    probe, nodes = Probe(), Nodes()
    session = Session(probe)
    stop = threading.Event()
    try:
        orders = [a for k, v in CWRU_ORDERS.items() for a in ("-p", f"bearings.de.{k}:={v}")]
        speed = 0.0 if number == 130 else rpm  # 130: set while running, as a tachometer would
        nodes.start("spindle_monitor", *monitor_args(
            "-p", "topic:=cwru/drive_end", "-p", "bearings.names:=['de']", "-p",
            "bearings.de.columns:=['de']", "-p", f"speed_rpm:={speed}", *orders),
            log=tmp_path / "monitor.log")
        wait_until(lambda: probe.node.count_subscribers("cwru/drive_end") > 0, "the monitor")
        start = time.monotonic()
        thread = publish_record(probe, "cwru/drive_end", x, fs, stop)
        if number == 130:
            session.wait_for("de", lambda s: s[2] == "WARN" and "not turning" in s[3],
                             "speed 0", start)
            start = time.monotonic()
            session.set_parameters("spindle_monitor", speed_rpm=rpm)
            found = session.wait_for("de", naming("outer race"), "outer race", start)
            print(found[3])
            assert float(found[4]["frequency_hz"]) == pytest.approx(
                CWRU_ORDERS["bpfo"] * rpm / 60.0, rel=0.01)
        else:
            wait_until(lambda: len([s for s in session.since(start, "de")
                                    if s[2] != "STALE"]) >= 4, "four assessments")
            statuses = [s for s in session.since(start, "de") if s[2] != "STALE"]
            print([s[3] for s in statuses])
            # no ERROR; the library itself gives this normal record 12-13 dB at BPFO in 2 of
            # 31 of its 2 s windows (a WARN), the other windows stay below 12 dB
            assert not [s for s in statuses if s[2] == "ERROR"], statuses
            assert len([s for s in statuses if s[2] == "WARN"]) <= 1, statuses
        stop.set()
        thread.join(timeout=5.0)
    finally:
        stop.set()
        nodes.kill_all()
        probe.close()


# --- bad input through the node --------------------------------------------------------------
def test_bad_input_warns_naming_it_and_the_node_recovers(tmp_path):
    """Noise on four sensors from a test publisher, spoilt on purpose one way after the other:
    a WARN naming the problem each time (never ERROR, the node stays up, each problem logged
    once), OK again once good data has filled the window."""
    from test_spindle_monitor_core import SENSORS, spindle_config

    probe, nodes = Probe(), Nodes()
    session = Session(probe)
    config = probe.publisher(String, "bad/spindle_config", LATCHED)
    samples = probe.publisher(Float64MultiArray, "bad/accelerometers")
    spoil = {"columns": None, "nan": 0, "layout": 0}
    stop = threading.Event()

    def feed():
        rng, n, begin = np.random.default_rng(3), 0, time.monotonic()
        while not stop.is_set():
            rows = np.column_stack(((n + np.arange(2560)) / 25600.0,
                                    rng.normal(size=(2560, len(SENSORS)))))
            if spoil["nan"]:
                rows[:50, 1] = np.nan
                spoil["nan"] -= 1
            msg = interface.sample_array(",".join(spoil["columns"] or ("t", *SENSORS)), rows)
            if spoil["layout"]:
                msg.layout.dim[0].label = "row"
                spoil["layout"] -= 1
            samples.publish(msg)
            n += 2560
            time.sleep(max(0.0, begin + n / 25600.0 - time.monotonic()))
    thread = threading.Thread(target=feed, daemon=True)
    log = tmp_path / "monitor.log"
    try:
        monitor = nodes.start("spindle_monitor", *monitor_args(
            "-p", "topic:=bad/accelerometers", "-p", "config_topic:=bad/spindle_config"),
            log=log)
        wait_until(lambda: probe.node.count_subscribers("bad/accelerometers") > 0, "monitor")
        thread.start()
        start = time.monotonic()
        session.wait_for("spindle_monitor", lambda s: s[2] == "WARN" and "no spindle_config"
                         in s[3], "no spindle_config", start)

        def recovered(what: str) -> None:
            begin = time.monotonic()
            for bearing in ("left", "right"):
                session.wait_for(bearing, is_ok, f"OK after {what}", begin)

        config.publish(String(data=spindle_config()))
        recovered("the configuration")
        cases = [("nan", 1, "left", "left_x: 50 samples NaN or infinite"),
                 ("columns", ("t", "left_q", *SENSORS[1:]), "left",
                  "column left_x missing from bad/accelerometers"),
                 ("layout", 1, "right", "message dropped (not a sample array")]
        for key, value, bearing, text in cases:
            begin = time.monotonic()
            spoil[key] = value
            session.wait_for(bearing, lambda s: s[2] == "WARN" and text in s[3], text, begin)
            spoil["columns"] = None
            recovered(key)
        begin = time.monotonic()
        config.publish(String(data=spindle_config(speed_rpm=0.0)))
        session.wait_for("left", lambda s: s[2] == "WARN" and "not turning" in s[3],
                         "speed 0", begin)
        config.publish(String(data=spindle_config()))
        recovered("speed 0")
        assert monitor.poll() is None
        assert not [s for s in session.since(start) if s[2] == "ERROR"]
    finally:
        stop.set()
        nodes.kill_all()
        probe.close()
    text = log.read_text()
    assert "Traceback" not in text
    assert text.count("left_x: 50 samples NaN or infinite") <= 2  # throttled (+ the change)


def test_help_is_plain_text():
    import subprocess
    import sys

    res = subprocess.run([str(Path(sys.executable).parent / "spindle_monitor"), "--help"],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and res.stdout.startswith("usage: spindle_monitor")
    assert "``" not in res.stdout and ":func:" not in res.stdout
    assert "bearings.<name>.bpfo" in res.stdout and "band_updates" in res.stdout
