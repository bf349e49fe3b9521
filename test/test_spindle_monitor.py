"""spindle_monitor end to end, every node in its own process: the twin healthy → OK for every
bearing; an outer-race, a ball and an inner-race spall set on the running twin through its
parameter service → the monitor names that fault of that bearing within window + 2 update
periods, and OK again as long after the spall is removed; a faulty run recorded and replayed
into the monitor gives the same statuses; the CWRU records published at their own rate, the
bearing given by parameters → the outer race in 130.mat, no alarm in 97.mat (48 kHz).

The fault levels reached come from the twin and the library (printed with -s); the test asks
for WARN or ERROR naming the fault (the level the twin's spall reaches in a 2 s window lies
near the ERROR threshold at the default speed)."""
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
from ros_harness import LATCHED, Nodes, Probe, stop_node, wait_until
from std_msgs.msg import Float64MultiArray, String

from rotor_bearing_sim import interface
from rotor_bearing_sim.config import config_from_yaml, frequencies_from_yaml, to_yaml
from rotor_bearing_sim.model import Rotor

WINDOW_S, UPDATE_S = 2.0, 1.0
#: the issue's latency, and what DDS delivery and a shared machine's scheduling add to it
LATENCY_S, SLACK_S = WINDOW_S + 2 * UPDATE_S, 1.5
RELAY = "monitor_test/spindle_config"
FAULTY = ("WARN", "ERROR")
CWRU = Path(__file__).resolve().parents[2] / "shared" / "data" / "cwru"
if not CWRU.is_dir():
    CWRU = Path("/work/shared/data/cwru")
#: CWRU's fault frequencies of the SKF 6205 (its README), multiples of the shaft frequency
CWRU_ORDERS = {"ftf": 0.39828, "bpfo": 3.5848, "bpfi": 5.4152, "bsf": 2.357}


def with_frequencies(text: str) -> str:
    """A spindle_config text with its characteristic frequencies (computed from the
    configuration if the twin did not put them in)."""
    if frequencies_from_yaml(text):
        return text
    cfg = config_from_yaml(text)
    return to_yaml(cfg, frequencies=Rotor(cfg).operating_frequencies(cfg.speed_rpm))


class Session:
    """The probe: the monitor's statuses as they come, the twin's configuration relayed with
    its frequencies, and calls of a node's parameter service."""

    def __init__(self, probe: Probe):
        self.probe = probe
        self._lock = threading.Lock()
        self.statuses: list[tuple[float, str, str, str, dict]] = []  # time, bearing, ...
        probe.node.create_subscription(DiagnosticArray, interface.DIAGNOSTICS, self._on_diag, 50)
        self._relay = probe.publisher(String, RELAY, LATCHED)
        probe.node.create_subscription(String, interface.CONFIG, self._on_config, LATCHED)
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

    def _on_config(self, msg: String) -> None:
        self._relay.publish(String(data=with_frequencies(msg.data)))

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


@pytest.fixture(scope="module")
def twin(tmp_path_factory):
    """The twin at 1000 rpm and the monitor (reading the relayed configuration), running
    through the module's tests in order."""
    logs = tmp_path_factory.mktemp("monitor")
    probe, nodes = Probe(), Nodes()
    session = Session(probe)
    try:
        nodes.start("spindle_sim", log=logs / "twin.log")
        nodes.start("spindle_monitor", *monitor_args("-p", f"config_topic:={RELAY}"),
                    log=logs / "monitor.log")
        yield session
    finally:
        nodes.kill_all()
        probe.close()
        print((logs / "monitor.log").read_text()[-3000:])


def test_healthy_twin_is_ok_for_every_bearing(twin):
    start = time.monotonic()
    for bearing in ("left", "right"):
        twin.wait_for(bearing, is_ok, "OK", start, timeout=60.0)
    later = time.monotonic()
    wait_until(lambda: len({s[1] for s in twin.since(later) if s[2] != "STALE"}) == 2
               and len(twin.since(later)) >= 6, "three more updates")
    assert not [s for s in twin.since(start) if s[2] == "ERROR"]


def inject(twin, bearing: str, part: str, name: str, **fault) -> None:
    """Set a spall on the running twin: the monitor names it within the latency; removed,
    OK again within the same."""
    params = {f"bearings.{bearing}.faults.{part}.{k}": v for k, v in fault.items()}
    start = time.monotonic()
    twin.set_parameters("spindle_sim", **params)
    found = twin.wait_for(bearing, naming(name), name, start, timeout=30.0)
    latency = found[0] - start
    wait_until(lambda: time.monotonic() > found[0] + 3 * UPDATE_S, "three more updates")
    faulty = [f"{s[2]} {s[3]}" for s in twin.since(start, bearing)]
    print(f"{bearing} {part}: reported after {latency:.1f} s: {faulty}")
    assert latency <= LATENCY_S + SLACK_S, faulty
    start = time.monotonic()
    twin.set_parameters("spindle_sim", **{f"bearings.{bearing}.faults.{part}.depth": 0.0})
    cleared = twin.wait_for(bearing, is_ok, "OK after the spall is removed", start)
    print(f"{bearing} {part} removed: OK after {cleared[0] - start:.1f} s")
    assert cleared[0] - start <= LATENCY_S + SLACK_S


def test_outer_race_spall_in_the_load_zone(twin):
    inject(twin, "left", "outer_race", "outer race", depth=2e-5, width=1e-3,
           position_deg=270.0)


def test_ball_spall(twin):
    inject(twin, "left", "ball", "ball", depth=2e-5, width=1e-3)


def test_inner_race_spall_under_a_radial_cutting_force(twin):
    """At 3000 rpm (the bands follow the speed: the monitor's speed_rpm value) with 200 N
    radial cutting force."""
    start = time.monotonic()
    twin.set_parameters("spindle_sim", speed_rpm=3000.0)
    wait_until(lambda: twin.wrench.get_subscription_count() > 0, "the twin's cutting_force")
    msg = Wrench()
    msg.force.x = 200.0
    twin.wrench.publish(msg)
    for bearing in ("left", "right"):
        twin.wait_for(bearing, lambda s: is_ok(s) and s[4].get("speed_rpm") == "3000",
                      "OK at 3000 rpm", start)
    inject(twin, "left", "inner_race", "inner race", depth=2e-5, width=1e-3)


# --- replay ----------------------------------------------------------------------------------
def test_a_replayed_faulty_run_gives_the_same_statuses(tmp_path):
    probe, nodes = Probe(), Nodes()
    session = Session(probe)
    bag = tmp_path / "faulty.mcap"
    try:
        twin = nodes.start("spindle_sim", "-p", "bearings.left.faults.ball.depth:=2e-5",
                           log=tmp_path / "twin.log")
        recorder = nodes.start("mcap_recorder", "-p", f"output:={bag}", "-p",
                               f"topics:=['{interface.ACCELEROMETERS}', '{RELAY}']",
                               log=tmp_path / "recorder.log")
        live = nodes.start("spindle_monitor", *monitor_args("-p", f"config_topic:={RELAY}"),
                           log=tmp_path / "live.log")
        start = time.monotonic()
        session.wait_for("left", lambda s: s[2] != "STALE", "a live assessment", start, 60.0)
        wait_until(lambda: len([s for s in session.since(start, "left")
                                if s[2] != "STALE"]) >= 6, "six live assessments")
        for proc in (live, recorder, twin):
            assert stop_node(proc) == 0
        live_statuses = [s for s in session.since(start) if s[2] != "STALE"]
        replay_start = time.monotonic()
        nodes.start("spindle_monitor", *monitor_args("-p", f"config_topic:={RELAY}"),
                    log=tmp_path / "replay.log")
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


@pytest.mark.skipif(not CWRU.is_dir(), reason="CWRU records not available")
@pytest.mark.parametrize("number", [130, 97])
def test_cwru_record_through_the_node(number, tmp_path):
    x, fs, rpm = cwru(number)
    probe, nodes = Probe(), Nodes()
    session = Session(probe)
    stop = threading.Event()
    try:
        orders = [a for k, v in CWRU_ORDERS.items() for a in ("-p", f"bearings.de.{k}:={v}")]
        nodes.start("spindle_monitor", *monitor_args(
            "-p", "topic:=cwru/drive_end", "-p", "bearings.names:=['de']", "-p",
            "bearings.de.columns:=['de']", "-p", f"speed_rpm:={rpm}", *orders),
            log=tmp_path / "monitor.log")
        wait_until(lambda: probe.node.count_subscribers("cwru/drive_end") > 0, "the monitor")
        start = time.monotonic()
        thread = publish_record(probe, "cwru/drive_end", x, fs, stop)
        if number == 130:
            found = session.wait_for("de", naming("outer race"), "outer race", start)
            print(found[3])
        else:
            wait_until(lambda: len([s for s in session.since(start, "de")
                                    if s[2] != "STALE"]) >= 3, "three assessments")
            statuses = [s for s in session.since(start, "de") if s[2] != "STALE"]
            print([s[3] for s in statuses])
            assert all(s[2] == "OK" for s in statuses), statuses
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
