"""spindle_sim: the twin in this process (rclpy executor on a thread) and the console script in
a subprocess, observed by an independent probe node: topics, types and layouts, row accounting,
the wrench balance, the f_o line moving with the speed, the characteristic frequencies in
spindle_config, a fault injected at run time against the offline simulator, rejected inputs and
parameters, reset, pause, divergence, a recording of the accelerometers, and the exit paths."""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import PoseStamped, Wrench  # noqa: E402
from jones_harris_reference import Geometry, JonesHarrisBearing  # noqa: E402
from processes import catches_signal  # noqa: E402
from rcl_interfaces.srv import SetParameters, SetParametersAtomically  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from reference_lines import axial_preload, bearing_lines  # noqa: E402
from ros_harness import (  # noqa: E402
    BIN,
    LATCHED,
    RELIABLE,
    WAIT_S,
    spin_until_shutdown,
    wait_until,
)
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_msgs.msg import Float64MultiArray, String  # noqa: E402
from std_srvs.srv import SetBool, Trigger  # noqa: E402
from tool_harness import call_main  # noqa: E402

from rotor_bearing_sim import interface as topics  # noqa: E402
from rotor_bearing_sim import log_analysis  # noqa: E402
from rotor_bearing_sim.cli import spindle_fft  # noqa: E402
from rotor_bearing_sim.config import (  # noqa: E402
    config_from_yaml,
    frequencies_from_yaml,
    load_config,
)
from rotor_bearing_sim.interface import MatrixArray, SampleArray, unpack  # noqa: E402
from rotor_bearing_sim.logs import McapLog  # noqa: E402
from rotor_bearing_sim.model import Rotor, precompile  # noqa: E402
from rotor_bearing_sim.model.bearing import Bearing  # noqa: E402
from rotor_bearing_sim.model.dynamics import Simulator  # noqa: E402
from rotor_bearing_sim.nodes import stop_request  # noqa: E402
from rotor_bearing_sim.nodes.spindle_sim import SpindleSimNode  # noqa: E402

pytestmark = pytest.mark.ros

FS = 25600.0  # default sample rate, samples/s
DEPTH = "bearings.left.faults.outer_race.depth"
ARRAY_TOPICS = (*topics.SAMPLE_TOPICS, *topics.MATRIX_TOPICS)
OTHER_TOPICS = {topics.POSE_STAMPED: PoseStamped, topics.CLOCK: Clock,
                topics.DIAGNOSTICS: DiagnosticArray}
#: no unbalance (its f_s line would blur the balance and the ball-pass spectrum)
BALANCED = {"rotor.eccentricity_a": 0.0, "rotor.eccentricity_b": 0.0}
#: the bearings without the default cage slip (a healthy twin's /diagnostics say faults none)
NO_SLIP = {"bearings.left.faults.cage_slip": 0.0, "bearings.right.faults.cage_slip": 0.0}
#: a load zone: 5 balls, light preload, 200 N radial load, so K^cg varies visibly at f_o
LOAD_ZONE = {**BALANCED, "bearings.left.ball_count": 5, "bearings.right.ball_count": 5,
             "bearings.left.preload": 70.0, "bearings.right.preload": 70.0,
             "rotor.static_force": [0.0, -200.0, 0.0, 0.0, 0.0]}


class Graph:
    """A probe node subscribed to every twin topic and, unless ``overrides`` is None, the twin
    itself in the same context, both spun on one executor thread. ``received[topic]`` holds
    (monotonic receive time, message)."""

    def __init__(self, overrides: dict | None = None):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.probe = Node("probe", context=self.context)
        self.twin = None if overrides is None else SpindleSimNode(
            context=self.context,
            parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])
        self.received: dict[str, list] = {}
        self._lock = threading.Lock()
        for topic in ARRAY_TOPICS:
            self._subscribe(Float64MultiArray, topic, RELIABLE)
        for topic, msg_type in OTHER_TOPICS.items():
            self._subscribe(msg_type, topic, RELIABLE)
        self._subscribe(String, topics.CONFIG, LATCHED)
        self.wrench = self.probe.create_publisher(Wrench, topics.CUTTING_FORCE, 10)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.probe)
        if self.twin is not None:
            self.executor.add_node(self.twin)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _subscribe(self, msg_type, topic, qos):
        self.received[topic] = []

        def on_message(msg):
            with self._lock:
                self.received[topic].append((time.monotonic(), msg))
        self.probe.create_subscription(msg_type, topic, on_message, qos)

    def _spin(self):
        spin_until_shutdown(self.context, self.executor)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.twin is not None:
            self.twin.destroy_node()
        self.probe.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=5)

    # --- observations -----------------------------------------------------------------------
    def messages(self, topic: str) -> list:
        with self._lock:
            return [m for _, m in self.received[topic]]

    def timed(self, topic: str) -> list:
        with self._lock:
            return list(self.received[topic])

    def count(self, topic: str) -> int:
        with self._lock:
            return len(self.received[topic])

    def rows(self, topic: str) -> tuple[tuple[str, ...], np.ndarray]:
        """Columns and every row received on a sample-array topic, in order."""
        msgs = self.messages(topic)
        assert msgs, f"nothing on {topic}"
        columns = unpack(msgs[0])[1]
        return columns, np.concatenate([unpack(m)[2] for m in msgs])

    def latest_t(self, topic: str = topics.POSE) -> float:
        msgs = self.messages(topic)
        return float(unpack(msgs[-1])[2][-1, 0]) if msgs else -1.0

    def wait_for_time(self, t: float, topic: str = topics.POSE) -> None:
        wait_until(lambda: self.latest_t(topic) >= t, f"simulation time {t} s on {topic}")

    def wait_for_span(self, seconds: float, topic: str = topics.POSE) -> float:
        """Wait until the rows received on ``topic`` span ``seconds``; returns the first t."""
        def first_t():
            msgs = self.messages(topic)
            return float(unpack(msgs[0])[2][0, 0]) if msgs else math.inf
        wait_until(lambda: self.latest_t(topic) - first_t() >= seconds,
                   f"{seconds} s of rows on {topic}")
        return first_t()

    def diagnostics(self) -> tuple[DiagnosticStatus | None, dict[str, str]]:
        """The latest status and its values ((None, {}) before the first)."""
        msgs = self.messages(topics.DIAGNOSTICS)
        if not msgs:
            return None, {}
        status = msgs[-1].status[0]
        return status, {kv.key: kv.value for kv in status.values}

    def level(self) -> int | None:
        status = self.diagnostics()[0]
        return None if status is None else status.level

    # --- actions ----------------------------------------------------------------------------
    def call(self, srv_type, name: str, request):
        client = self.probe.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=WAIT_S), name
        future = client.call_async(request)
        wait_until(future.done, f"{name} response")
        self.probe.destroy_client(client)
        return future.result()

    def set_parameter(self, name: str, value):
        request = SetParameters.Request(parameters=[Parameter(name, value=value)
                                                    .to_parameter_msg()])
        return self.call(SetParameters, "/spindle_sim/set_parameters", request).results[0]

    def set_parameters_atomically(self, values: dict):
        request = SetParametersAtomically.Request(parameters=[
            Parameter(k, value=v).to_parameter_msg() for k, v in values.items()])
        return self.call(SetParametersAtomically, "/spindle_sim/set_parameters_atomically",
                         request).result

    def config(self):
        """The latest spindle_config message's text."""
        return self.messages(topics.CONFIG)[-1].data

    def publish_wrench(self, fx=0.0, fy=0.0, fz=0.0, mx=0.0, my=0.0, mz=0.0) -> None:
        msg = Wrench()
        msg.force.x, msg.force.y, msg.force.z = fx, fy, fz
        msg.torque.x, msg.torque.y, msg.torque.z = mx, my, mz
        self.wrench.publish(msg)


def start_twin(*params: str) -> subprocess.Popen:
    args = [str(BIN / "spindle_sim"), "--ros-args"]
    for p in params:
        args += ["-p", p]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.fixture
def procs():
    started: list[subprocess.Popen] = []
    yield started
    for p in started:
        if p.poll() is None:
            p.kill()
            p.wait()


# --- in process -------------------------------------------------------------------------------
def test_refilled_messages_hold_exactly_the_new_values():
    """The messages the twin reuses for each tick: a sample array shrunk, grown and fed several
    pieces (some empty) has the layout and data of the rows stacked anew; a matrix, the latest
    matrix."""
    rng = np.random.default_rng(1)
    message = SampleArray("t,a,b,c")
    for sizes in ((3, 2), (1,), (0, 4, 0), (5,), (2, 0)):
        parts = [(rng.random(n), rng.random((n, 1, 3))) for n in sizes]
        msg = message.fill(parts)
        expected = np.vstack([np.column_stack((t, v.reshape(len(t), 3))) for t, v in parts])
        d0, d1 = msg.layout.dim
        assert (d0.label, d0.size, d0.stride) == ("sample", sum(sizes), 4 * sum(sizes))
        assert (d1.label, d1.size, d1.stride) == ("t,a,b,c", 4, 4)
        np.testing.assert_array_equal(unpack(msg)[2], expected)
    matrix = MatrixArray("x,y", 2)
    for m in (rng.random((2, 2)), rng.random((2, 2))):
        assert unpack(matrix.fill(m))[:2] == (("x", "y"), ("x", "y"))
        np.testing.assert_array_equal(unpack(matrix.message)[2], m)


def test_topics_types_and_layouts():
    """The contract as the README's topic table states it (names, types, columns)."""
    wall_start = time.time()
    with Graph({}) as g:
        wait_until(lambda: all(g.count(t) >= 5 for t in ARRAY_TOPICS) and all(
            g.count(t) >= 1 for t in (*OTHER_TOPICS, topics.CONFIG)), "every topic")
        types = dict(g.probe.get_topic_names_and_types())
        array = "std_msgs/msg/Float64MultiArray"
        for topic, msg_type in {
                "/mass_center/pose": array, "/mass_center/acceleration": array,
                "/bearing_loads": array, "/stiffness/samples": array, "/stiffness": array,
                "/damping": array, "/mass_center/pose_stamped": "geometry_msgs/msg/PoseStamped",
                "/clock": "rosgraph_msgs/msg/Clock",
                "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
                "/spindle_config": "std_msgs/msg/String",
                "/accelerometers": array,
                "/cutting_force": "geometry_msgs/msg/Wrench"}.items():
            assert types[topic] == [msg_type], topic

        dofs = "x,y,z,theta_x,theta_y"
        loads = ",".join(f"{b}.{f}" for b in ("left", "right")
                         for f in ("fx", "fy", "fz", "mx", "my"))
        expected = {"mass_center/pose": ("t," + dofs, 1),
                    "mass_center/acceleration": ("t,ddx,ddy,ddz,ddtheta_x,ddtheta_y", 1),
                    "bearing_loads": ("t," + loads, 1),
                    "accelerometers": ("t,left_x,left_y,right_x,right_y", 1),
                    "stiffness/samples": ("t," + ",".join(f"k{i}{j}" for i in range(1, 6)
                                                          for j in range(1, 6)), 8)}
        for topic, (columns, every) in expected.items():
            for msg in g.messages(topic):
                d0, d1 = msg.layout.dim
                assert (d0.label, d1.label) == ("sample", columns)
                assert (d0.stride, d1.size, d1.stride) == (d0.size * d1.size,
                                                          len(columns.split(",")), d1.size)
                assert len(msg.data) == d0.size * d1.size and d0.size > 0
            _, rows = g.rows(topic)
            # every sample since the previous message, none skipped
            np.testing.assert_allclose(np.diff(rows[:, 0]), every / FS, rtol=1e-6)

        _, pose = g.rows("mass_center/pose")
        _, loads = g.rows("bearing_loads")
        # total loads, preload included: each axial load is about the 100 N preload
        np.testing.assert_allclose(loads[:, [3, 8]], 100.0, rtol=0.05)
        for topic in ("stiffness", "damping"):
            for msg in g.messages(topic):
                rows_label, cols_label, m = unpack(msg)
                assert ",".join(rows_label) == ",".join(cols_label) == dofs
                assert m.shape == (5, 5) and np.all(np.diag(m) > 0)

        # pose_stamped, /clock: the latest sample of a message, stamped with simulation time
        last = {round(float(unpack(m)[2][-1, 0]) * 1e9): unpack(m)[2][-1] for m in
                g.messages("mass_center/pose")}
        for msg in g.messages("mass_center/pose_stamped")[:-2]:
            ns = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
            assert ns in last and msg.header.frame_id == "spindle"
            p = msg.pose.position
            assert (p.x, p.y, p.z) == tuple(last[ns][1:4])
        clock_ns = [c.clock.sec * 10**9 + c.clock.nanosec for c in g.messages("/clock")]
        assert set(clock_ns[:-2]) <= set(last) and clock_ns == sorted(clock_ns)

        cfg = config_from_yaml(g.messages("spindle_config")[0].data)
        assert cfg == load_config()
        status, values = g.diagnostics()
        assert status.name == "spindle_sim: twin" and status.hardware_id == "/spindle_sim"
        assert_ok_but_for_lag(status)
        for key in ("achieved_real_time_factor", "step_cost_us", "overruns", "rejected_inputs",
                    "sim_time_s", "samples_published"):
            assert key in values
        # /diagnostics: stamped with the node's clock (wall time, use_sim_time being false),
        # simulation time only as a value
        for msg in g.messages("/diagnostics"):
            stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
            assert wall_start - 0.01 <= stamp <= time.time()
        assert 0.0 < float(values["sim_time_s"]) <= g.latest_t() + 1.0
        assert float(values["step_cost_us"]) > 0.0


def test_wrench_step_is_balanced_by_the_bearing_loads():
    """After settling, ΣΔF_b = W and Σ(ΔM_b + L_b × ΔF_b) = the moment of W about the mass
    centre (W at the cutting nose), within 1 %."""
    cfg = load_config().with_parameters(**BALANCED)
    with Graph({**BALANCED, "real_time_factor": 2.0}) as g:
        g.wait_for_span(0.1, topics.BEARING_LOADS)
        t_before = g.latest_t(topics.BEARING_LOADS)
        w = np.array([300.0, -200.0, 400.0, 10.0, -6.0])
        g.publish_wrench(*w)
        g.wait_for_time(t_before + 0.7, topics.BEARING_LOADS)
        columns, rows = g.rows(topics.BEARING_LOADS)
    t = rows[:, 0]
    loads = rows[:, 1:].reshape(len(t), 2, 5)
    before = loads[(t <= t_before) & (t > t_before - 0.05)].mean(axis=0)
    after = loads[t > t[-1] - 0.1].mean(axis=0)
    d = after - before  # ΔF_b = [Fx, Fy, Fz, Mx, My] per bearing
    lb = np.array([b.position for b in cfg.bearings])
    ln = cfg.rotor.cutting_nose_position
    force = d[:, :3].sum(axis=0)
    # r × F with r = (0, 0, L): (−L Fy, L Fx)
    moment = np.array([(d[:, 3] - lb * d[:, 1]).sum(), (d[:, 4] + lb * d[:, 0]).sum()])
    w_moment = np.array([w[3] - ln * w[1], w[4] + ln * w[0]])
    assert np.linalg.norm(force - w[:3]) <= 0.01 * np.linalg.norm(w[:3])
    assert np.linalg.norm(moment - w_moment) <= 0.01 * np.linalg.norm(w_moment)


def _ball_pass_peak(rows, columns, t0, t1, column="k22") -> float:
    """Frequency (Hz) of the largest line of K^cg element ``column`` in [t0, t1)."""
    t = rows[:, 0]
    x = rows[(t >= t0) & (t < t1), columns.index(column)]
    spectrum = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size)))
    freqs = np.fft.rfftfreq(x.size, np.mean(np.diff(t)))
    return float(freqs[1 + np.argmax(spectrum[1:])])


def test_speed_change_moves_the_ball_pass_line():
    cfg = load_config().with_parameters(**LOAD_ZONE)
    rotor = Rotor(cfg)
    with Graph({**LOAD_ZONE, "real_time_factor": 4.0}) as g:
        t_start = g.wait_for_span(1.3, topics.STIFFNESS_SAMPLES)
        assert g.set_parameter("speed_rpm", 3000.0).successful
        t_set = g.latest_t(topics.STIFFNESS_SAMPLES)
        g.wait_for_time(t_set + 1.4, topics.STIFFNESS_SAMPLES)
        columns, rows = g.rows(topics.STIFFNESS_SAMPLES)
    resolution = 1.0  # Hz: 1 s windows
    for rpm, t0 in ((1000.0, t_start + 0.2), (3000.0, t_set + 0.3)):
        expected = rotor.characteristic_frequencies(rpm).bpfo
        peak = _ball_pass_peak(rows, columns, t0, t0 + 1.0)
        assert abs(peak - expected) <= 1.5 * resolution, rpm


def test_invalid_wrenches_are_rejected_and_the_last_valid_one_kept():
    with Graph({"real_time_factor": 1.0}) as g:
        g.wait_for_time(0.05)
        g.publish_wrench(100.0, 0.0, 0.0)
        wait_until(lambda: np.allclose(g.twin._sim.wrench, [100.0, 0, 0, 0, 0]), "wrench")
        for bad in ((math.nan, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0, math.inf),
                    (2e4, 0.0, 0.0), (0.0, 0.0, 0.0, 900.0, 900.0)):
            g.publish_wrench(*bad)
        wait_until(lambda: g.diagnostics()[1].get("rejected_inputs") == "4",
                   "4 rejected inputs in diagnostics")
        status, _ = g.diagnostics()
        assert status.level == DiagnosticStatus.WARN and "cutting_force" in status.message
        np.testing.assert_array_equal(g.twin._sim.wrench, [100.0, 0, 0, 0, 0])
        t = g.latest_t()
        g.wait_for_time(t + 0.1)  # still stepping
        g.publish_wrench(50.0, 0.0, 0.0, 0.0, 0.0, 5e3)  # torque.z: ignored, not over the limit
        wait_until(lambda: np.allclose(g.twin._sim.wrench, [50.0, 0, 0, 0, 0]), "wrench")
        assert g.diagnostics()[1].get("rejected_inputs") == "4"


def test_falling_behind_says_warn_without_a_gap():
    """A factor the machine cannot reach: diagnostics WARN with the achieved factor; the
    samples still come without a gap; a rejected input meanwhile is named beside it."""
    with Graph({"real_time_factor": 500.0}) as g:
        wait_until(lambda: g.level() == DiagnosticStatus.WARN
                   and "falling behind" in g.diagnostics()[0].message, "WARN: falling behind")
        status, values = g.diagnostics()
        assert "of 500× requested" in status.message
        assert 0.0 < float(values["achieved_real_time_factor"]) < 0.95 * 500.0
        _, rows = g.rows(topics.POSE)
        np.testing.assert_allclose(np.diff(rows[:, 0]), 1.0 / FS, rtol=1e-6)
        g.publish_wrench(math.nan, 0.0, 0.0)
        wait_until(lambda: "falling behind" in (m := g.diagnostics()[0].message)
                   and "rejected 1 cutting_force" in m, "both reasons in one status")


def test_parameters_rejected_with_a_reason_and_applied_at_runtime():
    with Graph({}) as g:
        wait_until(lambda: g.count(topics.CONFIG) >= 1, "spindle_config")
        for name, value, words in (("speed_rpm", -5.0, ("speed_rpm", "range")),
                                   ("speed_rpm", "fast", ("speed_rpm", "a number")),
                                   ("max_cutting_force", 0.0, ("max_cutting_force", "(0,")),
                                   ("rotor.mass", 6.0, ("read-only", "rotor.mass"))):
            result = g.set_parameter(name, value)
            assert not result.successful, (name, value)
            assert all(w in result.reason for w in words), result.reason
        assert g.set_parameter("speed_rpm", 2000).successful  # an integer is a number
        wait_until(lambda: config_from_yaml(g.messages(topics.CONFIG)[-1].data).speed_rpm
                   == 2000.0, "republished spindle_config")
        wait_until(lambda: g.diagnostics()[1].get("speed_rpm") == "2000", "diagnostics speed")


# --- characteristic frequencies and faults at run time -----------------------------------------
def _expected_lines(cfg, inertia: str, rpm: float) -> dict:
    """{bearing: lines} where spindle_config puts them: the paper's model (no ball inertia) at
    α_p, the closed form (the angle asserted to carry the preload by Eq 23 separately); with
    ball inertia the balls' speeds of each bearing's rest state at ``rpm`` by the independent
    Jones–Harris solution, with their equivalent contact angle."""
    out = {}
    for b in cfg.bearings:
        if inertia == "none":
            alpha = Bearing(b).preload_contact_angle
            lines = bearing_lines(b, rpm, alpha)
            lines["bpfo"] = lines.pop("f_o")
            lines["contact_angle_deg"] = math.degrees(alpha)
        else:
            lines = JonesHarrisBearing(Geometry.from_config(b), b.preload, b.preload_mode,
                                       inertia).lines(rpm)
        out[b.name] = lines
    return out


@pytest.mark.parametrize("inertia", ["none", "gyroscopic"])
def test_spindle_config_carries_the_characteristic_frequencies_at_the_operating_angle(
        inertia, tmp_path):
    """Every bearing's f_s, f_c, BPFO, BPFI, BSF where fault bands go, republished with a speed
    set at run time; the message text, fed back as a params file, starts the twin. The paper's
    model (model.ball_inertia none): at α_p, which carries the preload (Eq 23,
    K̄ Nb δ^1.5 sin α_p = F_a with δ = S_o (cos α_o / cos α_p − 1)), the same at every speed.
    With ball inertia (gyroscopic, the default): those of the balls' equilibrium at each speed
    against the independent Jones–Harris solution, the equivalent angle growing with speed."""
    cfg = load_config(overrides=[f"model.ball_inertia:={inertia}"])
    with Graph({"real_time_factor": 0.5, DEPTH: 1e-5,  # a fault: also in the file
                "model.ball_inertia": inertia}) as g:
        wait_until(lambda: g.count(topics.CONFIG) >= 1, "spindle_config")
        first = frequencies_from_yaml(g.config())
        assert g.set_parameter("speed_rpm", 3000.0).successful
        wait_until(lambda: config_from_yaml(g.config()).speed_rpm == 3000.0, "new speed")
        text = g.config()
    second = frequencies_from_yaml(text)
    assert config_from_yaml(text).model.ball_inertia == inertia  # the model the lines are of
    assert set(first) == set(second) == {"left", "right"}
    for values, rpm in ((first, 1000.0), (second, 3000.0)):
        for name, expected in _expected_lines(cfg, inertia, rpm).items():
            for key, value in expected.items():
                assert getattr(values[name], key) == pytest.approx(value, rel=1e-9), (rpm, key)
    for b in cfg.bearings:
        alpha = math.radians(first[b.name].contact_angle_deg)
        assert alpha > math.radians(b.contact_angle_deg)
        if inertia == "none":
            assert axial_preload(b, alpha, Bearing(b).hertz_constant) == pytest.approx(
                b.preload, rel=1e-9)
            assert second[b.name].contact_angle_deg == first[b.name].contact_angle_deg
        else:
            assert second[b.name].contact_angle_deg > first[b.name].contact_angle_deg
    saved = tmp_path / "spindle_config.yaml"
    saved.write_text(text)
    res = subprocess.run([str(BIN / "spindle_sim"), "--ros-args", "--params-file", str(saved),
                          "-p", "max_duration:=0.05", "-p", "real_time_factor:=0.0"],
                         capture_output=True, text=True, timeout=WAIT_S)
    assert res.returncode == 0, res.stderr
    assert "ignoring 12 parameters characteristic_frequencies.*" in res.stderr
    assert "at 3000 rpm" in res.stderr and "faults on left: outer race spall 1 mm × 10 µm" \
        in res.stderr


def test_fault_set_at_runtime_acts_from_the_next_sample_as_offline():
    """An outer-race spall set through the parameter service (as ``ros2 param set``): the
    twin's bearing loads and accelerometers are those of the offline simulator given the same
    fault from the first sample of the next message on (healthy until then); the fault is
    republished in spindle_config and named in /diagnostics; removing it heals the bearing."""
    cfg = load_config().with_parameters(real_time_factor=2.0, **NO_SLIP)
    faulty = cfg.with_parameters(**{DEPTH: 2.0e-5})
    with Graph({"real_time_factor": 2.0, **NO_SLIP}) as g:
        g.wait_for_span(0.2, topics.ACCELEROMETERS)
        wait_until(lambda: g.diagnostics()[1].get("faults") == "none", "healthy diagnostics")
        received = g.latest_t(topics.BEARING_LOADS)
        assert g.set_parameter(DEPTH, 2.0e-5).successful
        wait_until(lambda: config_from_yaml(g.config()) == faulty, "the fault republished")
        wait_until(lambda: g.diagnostics()[1].get("faults") == "left", "fault in diagnostics")
        status, values = g.diagnostics()
        since = float(values["faults_since_s"])
        assert values["faults.left"] == "outer race spall 1 mm × 20 µm at 270°"
        assert "faults.right" not in values and "simulated faults on left" in status.message
        assert_ok_but_for_lag(status)  # the simulated fault is the bearing's, not the twin's
        g.wait_for_time(g.latest_t(topics.ACCELEROMETERS) + 0.3, topics.ACCELEROMETERS)
        _, loads = g.rows(topics.BEARING_LOADS)
        _, acc = g.rows(topics.ACCELEROMETERS)
        firsts = [round(unpack(m)[2][0, 0] * FS) for m in g.messages(topics.BEARING_LOADS)]
        assert g.set_parameter(DEPTH, 0.0).successful
        wait_until(lambda: g.diagnostics()[1].get("faults") == "none", "fault removed")
        assert config_from_yaml(g.config()) == cfg
    k = round(since * FS)  # the sample from which the fault acts
    assert k > round(received * FS)
    assert k in firsts  # the first sample of a message: the tick after the change
    assert_as_offline(cfg, faulty, since, loads, acc)


def assert_ok_but_for_lag(status: DiagnosticStatus) -> None:
    """The twin's status is OK, or WARN only for falling behind real time (which a busy
    machine may cause and which is not what the caller checks)."""
    assert status.level == DiagnosticStatus.OK or (
        status.level == DiagnosticStatus.WARN and status.message.startswith("falling behind")
        and "rejected" not in status.message), status.message


def assert_as_offline(cfg, faulty, since: float, loads: np.ndarray, acc: np.ndarray) -> None:
    """The bearing_loads and accelerometers rows received are the offline simulator's, given
    ``faulty``'s faults from simulation time ``since`` on (``cfg`` before)."""
    # sample indices: the probe may have missed the first messages
    i_l, i_a = round(loads[0, 0] * FS), round(acc[0, 0] * FS)
    end = min(i_l + loads.shape[0], i_a + acc.shape[0])
    k = round(since * FS)
    assert since == pytest.approx(k / FS, abs=1e-6) and k > i_l
    sim = Simulator(cfg)
    before = sim.run(k)
    sim.set_faults(faulty)
    after = sim.run(end - k)
    ref_loads = np.vstack([before.bearing_loads, after.bearing_loads]).reshape(end, -1)
    ref_acc = np.vstack([before.accelerometers, after.accelerometers])
    np.testing.assert_allclose(loads[:end - i_l, 1:], ref_loads[i_l:], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(acc[:end - i_a, 1:], ref_acc[i_a:], rtol=1e-9, atol=1e-6)
    # the spall's impacts ring the left housing far above its 0.05 m/s² noise
    assert ref_acc[k:, 1].std() > 10.0 * ref_acc[:k, 1].std()


def test_a_fault_set_while_the_stepping_loops_load_waits_for_them_and_no_topic_stalls(
        monkeypatch):
    """A fault set before the twin has loaded the stepping loops of the faults (held here, as
    a cold compilation holds them) is accepted and republished at once but simulated only from
    the first tick after they are loaded, then exactly as offline; meanwhile the samples keep
    coming at the requested rate without a gap, and /diagnostics says the fault waits."""
    release = threading.Event()
    load = precompile.compile_stepping_loops

    def held(*args, **kwargs):
        release.wait(WAIT_S)
        load(*args, **kwargs)

    monkeypatch.setattr(precompile, "compile_stepping_loops", held)
    cfg = load_config().with_parameters(real_time_factor=2.0, **NO_SLIP)
    faulty = cfg.with_parameters(**{DEPTH: 2.0e-5})
    with Graph({"real_time_factor": 2.0, **NO_SLIP}) as g:
        g.wait_for_span(0.2, topics.ACCELEROMETERS)
        assert g.set_parameter(DEPTH, 2.0e-5).successful
        wait_until(lambda: config_from_yaml(g.config()) == faulty, "the fault republished")
        wait_until(lambda: "once the stepping loops are loaded" in getattr(
            g.diagnostics()[0], "message", ""), "the fault waiting in diagnostics")
        assert g.diagnostics()[1]["faults"] == "none"
        held_at, wall = g.latest_t(), time.monotonic()
        g.wait_for_time(held_at + 1.0)  # the twin runs on while the loops load
        achieved = (g.latest_t() - held_at) / (time.monotonic() - wall)
        release.set()
        wait_until(lambda: g.diagnostics()[1].get("faults") == "left", "the fault simulated")
        since = float(g.diagnostics()[1]["faults_since_s"])
        g.wait_for_time(since + 0.3, topics.ACCELEROMETERS)
        _, pose = g.rows(topics.POSE)
        _, loads = g.rows(topics.BEARING_LOADS)
        _, acc = g.rows(topics.ACCELEROMETERS)
    assert since >= held_at + 1.0
    assert achieved > 0.5 * 2.0  # real time kept within the load of a shared machine
    np.testing.assert_allclose(np.diff(pose[:, 0]), 1.0 / FS, rtol=1e-6)  # no gap
    assert_as_offline(cfg, faulty, since, loads, acc)


def test_a_twin_started_with_a_fault_is_the_twin_given_it_while_running():
    """The twin started with an outer-race spall in its parameters publishes the bearing loads
    and accelerometer readings of the offline simulator started healthy and given the same
    fault while running (at t = 0): the preload reaction and the rest state are the healthy
    bearings' whichever way the fault arrives."""
    cfg = load_config().with_parameters(real_time_factor=2.0)
    spall = {DEPTH: 2.0e-5, "bearings.left.faults.outer_race.position_deg": 0.0}
    faulty = cfg.with_parameters(**spall)
    with Graph({"real_time_factor": 2.0, **spall}) as g:
        g.wait_for_span(0.1, topics.ACCELEROMETERS)
        assert config_from_yaml(g.config()) == faulty
        _, loads = g.rows(topics.BEARING_LOADS)
        _, acc = g.rows(topics.ACCELEROMETERS)
    i_l, i_a = round(loads[0, 0] * FS), round(acc[0, 0] * FS)
    end = min(i_l + loads.shape[0], i_a + acc.shape[0])
    sim = Simulator(cfg)
    sim.set_faults(faulty)
    ref = sim.run(end)
    np.testing.assert_allclose(loads[:end - i_l, 1:], ref.bearing_loads[i_l:].reshape(
        end - i_l, -1), rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(acc[:end - i_a, 1:], ref.accelerometers[i_a:], rtol=1e-9,
                               atol=1e-6)


def test_bad_runtime_faults_are_refused_with_the_reason_and_related_ones_set_together():
    """A ball index beyond ball_count, a negative depth, waviness orders without their
    amplitudes are refused naming the parameter; orders, amplitudes and phases set in one
    atomic call are taken; the sensor parameters are read-only."""
    with Graph({"real_time_factor": 0.5, **NO_SLIP}) as g:
        wait_until(lambda: g.count(topics.CONFIG) >= 1, "spindle_config")
        orders = "bearings.left.faults.outer_waviness.orders"
        for name, value, words in (
                ("bearings.left.faults.ball.index", 17,
                 ("'bearings.left.faults.ball.index' = 17", "[1, 16]")),
                (DEPTH, -1e-5, (DEPTH, "range")),
                (orders, [16], (orders, "one entry per order", "set_parameters_atomically")),
                ("sensors.accelerometers.left_x.noise_rms", 0.1,
                 ("read-only", "sensors.accelerometers.left_x.noise_rms"))):
            result = g.set_parameter(name, value)
            assert not result.successful, name
            assert all(w in result.reason for w in words), result.reason
        result = g.set_parameters_atomically({
            orders: [16, 17], "bearings.left.faults.outer_waviness.amplitudes": [1e-6, 5e-7],
            "bearings.left.faults.outer_waviness.phases_deg": [0.0, 90.0]})
        assert result.successful, result.reason
        wait_until(lambda: config_from_yaml(g.config()).bearing("left").faults.outer_waviness
                   .orders == (16, 17), "the waviness republished")
        wave = config_from_yaml(g.config()).bearing("left").faults.outer_waviness
        assert wave.amplitudes == (1e-6, 5e-7) and wave.phases_deg == (0.0, 90.0)
        wait_until(lambda: "faults.left" in g.diagnostics()[1], "waviness in diagnostics")
        assert g.diagnostics()[1]["faults.left"] == ("outer-race waviness orders 16, 17, "
                                                     "amplitude up to 1 µm")


def test_pause_reset_and_recovery_from_divergence():
    with Graph({"real_time_factor": 2.0, "simulation.max_ball_deformation": 1e-5}) as g:
        g.wait_for_time(0.1)
        q0 = g.twin._sim.equilibrium  # the state ~/reset returns to
        assert g.call(SetBool, "/spindle_sim/pause", SetBool.Request(data=True)).success
        time.sleep(0.1)  # messages in flight
        n = g.count(topics.POSE)
        time.sleep(0.4)
        assert g.count(topics.POSE) == n
        assert g.call(SetBool, "/spindle_sim/pause", SetBool.Request(data=False)).success
        g.wait_for_time(g.latest_t() + 0.1)
        _, rows = g.rows(topics.POSE)
        np.testing.assert_allclose(np.diff(rows[:, 0]), 1 / FS, rtol=1e-6)  # no gap

        g.publish_wrench(2000.0)  # crushes a ball beyond max_ball_deformation
        wait_until(lambda: g.level() == DiagnosticStatus.ERROR, "ERROR")
        assert "max_ball_deformation" in g.diagnostics()[0].message
        time.sleep(0.1)
        n = g.count(topics.POSE)
        time.sleep(0.3)
        assert g.count(topics.POSE) == n  # stepping stopped, node still serving

        t = g.latest_t()
        reply = g.call(Trigger, "/spindle_sim/reset", Trigger.Request())
        assert reply.success and "max_ball_deformation" in reply.message
        g.wait_for_time(t + 0.2)
        wait_until(lambda: g.level() == DiagnosticStatus.OK, "OK again")
        _, rows = g.rows(topics.POSE)
        first = rows[rows[:, 0] > t][0]  # stepping resumes from the static equilibrium
        np.testing.assert_allclose(first[1:], q0, rtol=1e-12, atol=1e-18)


# --- console script ---------------------------------------------------------------------------
@pytest.mark.realtime
def test_rows_follow_the_sample_rate_in_real_time(procs):
    """At real-time factor 1, the rows published over 10 s of wall time, from 2 s after the
    first message (the start-up: its first ticks, and the subscriber matched, may leave the
    twin a few hundred milliseconds behind, which it catches up), come at the sample
    rate (a line through rows received against receive time: within 1 %), and their total
    is sample rate × the time between the first and last message within one publish period and
    30 ms of samples (the delivery jitter of a message; a tick's rows follow its wall time)."""
    with Graph() as g:
        procs.append(start_twin())
        wait_until(lambda: g.count(topics.POSE) > 0, "the twin's first message")
        wait_until(lambda: (g.timed(topics.POSE)[-1][0]
                            - g.timed(topics.POSE)[0][0]) > 12.1, "12 s of messages",
                   timeout=30.0)
        msgs = g.timed(topics.POSE)
    recv = np.array([w for w, _ in msgs])
    i0 = int(np.searchsorted(recv, recv[0] + 2.0))  # past start-up
    blocks = [unpack(m)[2] for _, m in msgs]
    rows = sum(b.shape[0] for b in blocks[i0 + 1:])
    # the rows received against their receive times: the slope is the achieved sample rate
    # (a least-squares line averages out the delivery jitter of single messages)
    cumulative = np.cumsum([b.shape[0] for b in blocks[i0:]])
    slope = np.polyfit(recv[i0:], cumulative, 1)[0]
    assert slope == pytest.approx(FS, rel=0.01)
    # the total: within one publish period (a message delivered a tick late) and 30 ms
    period = 1.0 / load_config().twin.publish_rate
    assert abs(rows - FS * (recv[-1] - recv[i0])) <= (period + 0.03) * FS
    assert blocks[-1][-1, 0] - blocks[i0][-1, 0] == pytest.approx(rows / FS, abs=1e-9)


def test_accelerometers_are_recorded_and_read_back(tmp_path, procs, capsys):
    """The recorder takes the accelerometers by default; an independent reader (mcap with
    mcap_ros2's CDR decoder) finds every sample of them, equal to the offline simulator's of
    the recorded configuration (a spall on the left bearing); logs.McapLog and spindle_fft
    read them in m/s²; mcap_player replays them unchanged."""
    out = tmp_path / "run.mcap"
    recorder = subprocess.Popen([str(BIN / "mcap_recorder"), "--ros-args", "-p",
                                 f"output:={out}"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
    procs.append(recorder)
    procs.append(start_twin("max_duration:=0.5", "real_time_factor:=0.0",
                            "wait_for_subscribers:=1", f"{DEPTH}:=2.0e-5"))
    _, err = procs[-1].communicate(timeout=2 * WAIT_S)
    assert procs[-1].returncode == 0, err
    recorder.send_signal(signal.SIGINT)
    _, err = recorder.communicate(timeout=WAIT_S)
    assert recorder.returncode == 0, err

    blocks, labels = [], set()
    with open(out, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, _, _, msg in reader.iter_decoded_messages(topics=["/accelerometers"]):
            rows, cols = msg.layout.dim
            labels.add(cols.label)
            blocks.append(np.asarray(msg.data).reshape(rows.size, cols.size))
    assert labels == {"t,left_x,left_y,right_x,right_y"}
    data = np.vstack(blocks)
    n = round(0.5 * FS)
    assert data.shape == (n, 5)
    np.testing.assert_allclose(data[:, 0], np.arange(n) / FS, rtol=1e-9, atol=1e-12)

    log = McapLog(out)
    series = log.array(topics.ACCELEROMETERS)
    np.testing.assert_array_equal(series.data, data)
    assert (series.unit("left_y"), series.unit("t")) == ("m/s²", "s")
    cfg = log.configs()[0][1]
    assert cfg.bearing("left").faults.outer_race.depth == 2.0e-5
    np.testing.assert_allclose(data[:, 1:], Simulator(cfg).run(n).accelerometers, rtol=1e-9,
                               atol=1e-6)
    assert log_analysis.analyse(log, topic=topics.ACCELEROMETERS).signal == "left_x"
    assert spindle_fft.main([str(out), "--topic", topics.ACCELEROMETERS, "--column", "left_y",
                             "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert (result["signal"], result["unit"], result["samples"]) == ("left_y", "m/s²", n)

    with Graph() as g:  # mcap_player replays them as recorded
        procs.append(subprocess.Popen(
            [str(BIN / "mcap_player"), "--ros-args", "-p", f"input:={out}", "-p",
             "topics:=[/accelerometers]", "-p", "wait_for_subscribers:=1"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True))
        wait_until(lambda: g.count(topics.ACCELEROMETERS) >= len(blocks), "the replay")
        columns, replayed = g.rows(topics.ACCELEROMETERS)
    assert ",".join(columns) == "t,left_x,left_y,right_x,right_y"
    np.testing.assert_array_equal(replayed, data)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_exits_cleanly(procs, sig):
    with Graph() as g:
        procs.append(start_twin())
        wait_until(lambda: g.count(topics.POSE) > 0, "the twin's first message")
    procs[0].send_signal(sig)
    out, err = procs[0].communicate(timeout=WAIT_S)
    assert procs[0].returncode == 0, err
    assert "Traceback" not in err and "published" in err


def test_max_duration_ends_with_status_0(procs):
    procs.append(start_twin("max_duration:=0.5", "real_time_factor:=0.0"))
    _, err = procs[0].communicate(timeout=WAIT_S)
    assert procs[0].returncode == 0, err
    assert "published 12800 samples up to t = 0.500000 s" in err


def test_params_file_typo_fails_but_a_shared_section_is_tolerated(tmp_path, capfd):
    """An unknown name in the node's own section is an error; in a /** section (shared by
    every node of a launch) it is ignored with a warning."""
    typo = tmp_path / "typo.yaml"
    typo.write_text("spindle_sim:\n  ros__parameters:\n    speed_rmp: 3000.0\n")
    res = call_main("spindle_sim", ["--ros-args", "--params-file", str(typo)], capfd)
    assert res.returncode == 2 and "unknown parameter 'speed_rmp'" in res.stderr, res.stderr
    shared = tmp_path / "shared.yaml"
    shared.write_text("/**:\n  ros__parameters:\n    output: run.mcap\n"
                      "spindle_sim:\n  ros__parameters:\n    max_duration: 0.05\n"
                      "    real_time_factor: 0.0\n")
    res = call_main("spindle_sim", ["--ros-args", "--params-file", str(shared)], capfd)
    assert res.returncode == 0, res.stderr
    assert "ignoring unknown parameter 'output'" in res.stderr


def test_a_signal_only_requests_a_stop():
    """The handler the console scripts install first neither raises nor exits: a signal
    landing inside an import cannot become that import's error or be swallowed."""
    previous = stop_request.handle_signals()
    try:
        os.kill(os.getpid(), signal.SIGTERM)
        wait_until(stop_request.REQUESTED.is_set, "the stop request", timeout=5.0)
    finally:
        stop_request.restore(previous)
    assert not stop_request.REQUESTED.is_set() and signal.getsignal(signal.SIGTERM) == previous[
        signal.SIGTERM]


@pytest.mark.parametrize("delay_s", [0.0, 0.1, 0.2, 0.4, 0.7, 1.0])
@pytest.mark.parametrize("executable", ["spindle_sim", "mcap_recorder"])
def test_signal_during_start_up_exits_cleanly(executable, delay_s, tmp_path):
    """SIGTERM at moments through the start-up (numpy, rclpy and the kernels importing, then
    the node being built, then running): status 0, no traceback, no hang, and a recording, if
    begun, readable to its end. A handler that raised there once surfaced as numpy's
    ImportError and once was swallowed."""
    out = tmp_path / "run.mcap"
    proc = subprocess.Popen([str(BIN / executable), "--ros-args", "-p", f"output:={out}"]
                            if executable == "mcap_recorder" else
                            [str(BIN / executable), "--ros-args"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_until(lambda: catches_signal(proc.pid, signal.SIGTERM), "the entry point's handler",
                   timeout=5.0)
        time.sleep(delay_s)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=WAIT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0 and "Traceback" not in err, err
    if out.exists():
        with open(out, "rb") as f:
            assert make_reader(f).get_summary() is not None


@pytest.mark.parametrize("args, words", [
    (["-p", "speed_rmp:=3000.0"], "unknown parameter 'speed_rmp'"),
    (["-p", "bearings.front.preload:=50.0"], "'front' is not in bearings.names"),
    (["-p", "bearings.left.ball_count:=2"], "'bearings.left.ball_count' = 2"),
    (["-p", "real_time_factor:=fast"], "'real_time_factor' = 'fast'"),
    (["--params-file", "/nonexistent/spindle.yaml"], "'/nonexistent/spindle.yaml'"),
])
def test_bad_start_parameter_is_one_line_and_exit_2(capfd, args, words):
    res = call_main("spindle_sim", ["--ros-args", *args], capfd)  # test_bad_inputs.py: the script
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and lines[0].startswith("spindle_sim: error:")
