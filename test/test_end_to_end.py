"""End to end: spindle_demo, the loop a user runs (``make demo``): the twin, the condition
monitor and the recorder, each its own process, at real time; an outer-race spall set on the
left bearing through the twin's parameter service; the monitor's status changes printed; then
spindle_fft on the log — the unbalance line before the fault, the spall's ball pass in K^cg
after it, and the offline envelope analysis giving the node's fault levels.

The default spindle at its 1000 rpm, 10 s simulated, the spall set at 4 s.
"""
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from reference_lines import bearing_lines

from rotor_bearing_sim.cli import spindle_demo, spindle_fft
from rotor_bearing_sim.config import frequencies_from_yaml, load_config
from rotor_bearing_sim.interface import (
    ACCELEROMETERS,
    CONFIG,
    DIAGNOSTICS,
    MONITOR_INDICATORS,
    POSE,
    labels,
)
from rotor_bearing_sim.logs import McapLog
from rotor_bearing_sim.model import spectra
from rotor_bearing_sim.model.dynamics import Simulator
from rotor_bearing_sim.monitoring.monitor import INDICATOR_COLUMNS

pytestmark = [pytest.mark.ros, pytest.mark.slow]

DURATION = 10.0
FAULT_AT = 4.0
SETTLE = 0.5  # s of start-up transient left out of the spectra
RPM = load_config().speed_rpm
#: the monitor reports a fault within its window and two updates (the issue's latency), plus
#: the slack of a loaded machine
LATENCY_S = spindle_demo.WINDOW_S + 2 * spindle_demo.UPDATE_S + 2.0
CHANGE = re.compile(r"^t=([\d.]+) s (\w+): (?:(\w+) → )?(\w+) (.*)$")


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    argv = [sys.executable, "-m", "rotor_bearing_sim.cli.spindle_demo", "--duration",
            str(DURATION), "--fault-at", str(FAULT_AT), "--out", str(out)]
    res = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    return out, res


def changes(stdout: str, bearing: str) -> list[tuple[float, str | None, str, str]]:
    """(t, from, to, message) of each printed status change of ``bearing``."""
    out = []
    for line in stdout.splitlines():
        m = CHANGE.match(line)
        if m and m.group(2) == bearing and m.group(4) in ("OK", "WARN", "ERROR", "STALE"):
            out.append((float(m.group(1)), m.group(3), m.group(4), m.group(5)))
    return out


def fft(capsys, log, *argv):
    assert spindle_fft.main([str(log), *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_demo_leaves_log_plots_and_summary(demo):
    out, res = demo
    for name in ("spindle.mcap", "spectrum_y.png", "spectrum_k35.png",
                 "envelope_healthy_vs_faulty.png", "summary.json"):
        assert (out / name).stat().st_size > 1000, name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["simulated_s"] == DURATION
    assert FAULT_AT <= summary["fault"]["set_at_s"] < FAULT_AT + 1.0
    assert summary["envelope"]["faulty"]["bearings"]["left"]["fault"] == "bpfo"
    assert "K_35" in res.stdout and "outer-race spall set" in res.stdout


def test_monitor_reports_the_outer_race_spall(demo):
    """The left bearing is OK (after its window filled) until the spall, then ERROR naming
    its outer race at theory's BPFO (closed form at the operating contact angle the twin's
    spindle_config states, within 1 %) within the latency."""
    out, res = demo
    set_at = json.loads((out / "summary.json").read_text())["fault"]["set_at_s"]
    left = changes(res.stdout, "left")
    before = [c for c in left if c[0] < set_at]
    assert before and before[-1][2] == "OK", left
    assert {c[2] for c in before} <= {"OK", "STALE"}, left
    errors = [c for c in left if c[2] == "ERROR"]
    assert errors, res.stdout
    t, _, _, message = errors[0]
    assert set_at < t <= set_at + LATENCY_S, (set_at, left)
    assert message.startswith("outer race (BPFO "), message
    text = next(m.data for m in _messages(out, CONFIG))
    alpha_p = math.radians(frequencies_from_yaml(text)["left"].contact_angle_deg)
    bpfo = bearing_lines(load_config().bearings[0], RPM, alpha_p)["f_o"]
    found = float(re.search(r"BPFO ([\d.]+) Hz", message).group(1))
    assert found == pytest.approx(bpfo, rel=0.01)


def _messages(out, topic):
    """The decoded messages of ``topic`` in the demo's log."""
    with open(out / "spindle.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [m for *_, m in reader.iter_decoded_messages(topics=[f"/{topic.lstrip('/')}"])]


def test_recording_holds_every_sample_and_the_statuses(demo):
    """The twin waits for the recorder and the monitor (wait_for_subscribers), so the log
    holds every accelerometer sample from t = 0, the monitor's statuses and indicators."""
    out, _ = demo
    log = McapLog(str(out / "spindle.mcap"))
    t = log.array(ACCELEROMETERS).t
    rate = load_config().simulation.sample_rate
    assert t[0] == 0.0 and t.size == round(DURATION * rate)
    np.testing.assert_allclose(np.diff(t), 1.0 / rate, rtol=1e-6)
    names = {s.name for m in _messages(out, DIAGNOSTICS) for s in m.status}
    assert {"spindle_monitor: left", "spindle_monitor: right"} <= names
    assert _messages(out, MONITOR_INDICATORS)


def test_offline_envelope_levels_are_the_node_s(demo, capsys):
    """spindle_fft --envelope over the window of each of the node's last indicator rows (the
    band it demodulated, its 2 s ending at the row's t) gives its fault levels within
    0.5 dB."""
    out, _ = demo
    rows = []
    for m in _messages(out, MONITOR_INDICATORS):
        sensors, columns = labels(m.layout.dim[0]), labels(m.layout.dim[1])
        assert columns == INDICATOR_COLUMNS
        rows.append((sensors, np.asarray(m.data).reshape(len(sensors), len(columns))))
    rate = load_config().simulation.sample_rate
    compared = 0
    for sensors, table in rows[-3:]:
        for sensor, row in zip(sensors, table):
            values = dict(zip(INDICATOR_COLUMNS, row))
            if not np.isfinite(values["t"]):
                continue
            start = values["t"] - spindle_demo.WINDOW_S + 1.0 / rate
            res = fft(capsys, out / "spindle.mcap", "--envelope", "--column", sensor,
                      "--band", repr(float(values["band_lo_hz"])),
                      repr(float(values["band_hi_hz"])), "--start", repr(float(start)),
                      "--duration", str(spindle_demo.WINDOW_S))
            (offline,) = res["sensors"]
            assert offline["band_passed"]["kurtosis"] == pytest.approx(
                values["band_kurtosis"], rel=1e-3)
            for key in ("bpfo", "bpfi", "bsf", "ftf"):
                assert abs(offline["levels_db"][key] - values[f"{key}_db"]) <= 0.5, (
                    sensor, key, offline["levels_db"], values)
            compared += 1
    assert compared >= 4


def test_unbalance_line_before_the_fault(demo, capsys):
    """Before the fault the recorded y spectrum shows f_s at the unbalance amplitude: that of
    a least-squares sine fit of the recorded y at f_s (time domain, no spectrum code), and
    that of the same model run offline."""
    out, _ = demo
    end = FAULT_AT - 0.1
    res = fft(capsys, out / "spindle.mcap", "--topic", POSE, "--column", "y", "--start",
              str(SETTLE), "--end", str(end))
    top = res["peaks"][0]
    f_s = RPM / 60.0
    assert top["label"] == "f_s"
    assert top["frequency_hz"] == pytest.approx(f_s, abs=res["frequency_resolution_hz"])
    pose = McapLog(str(out / "spindle.mcap")).array(POSE)
    keep = (pose.t >= SETTLE) & (pose.t <= end)
    t, y = pose.t[keep], pose.column("y")[keep]
    basis = np.column_stack([np.cos(2 * np.pi * f_s * t), np.sin(2 * np.pi * f_s * t),
                             np.ones_like(t)])
    (c, s, _mean), *_ = np.linalg.lstsq(basis, y, rcond=None)
    assert top["amplitude"] == pytest.approx(np.hypot(c, s), rel=0.01)
    sim = Simulator(load_config(overrides=[f"speed_rpm:={RPM}"]))
    ref = sim.run(int(end * sim.sample_rate) + 1)
    ref_keep = (ref.t >= SETTLE) & (ref.t <= end)
    f, a = spectra.amplitude_spectrum(ref.q[ref_keep, 1], sim.sample_rate)
    assert top["amplitude"] == pytest.approx(spectra.find_peaks(f, a, max_peaks=1)[0].amplitude,
                                             rel=0.01)


def test_spall_puts_the_ball_pass_into_the_vertical_stiffness(demo, capsys):
    """K_22 (vertical, stiffness/samples): no line at f_o while healthy (every ball
    preloaded); with the spall in the load zone f_o is among its three largest lines (the
    demo's 1 % cage slip spreads them and the harmonics)."""
    out, _ = demo
    f_o = bearing_lines(load_config().bearings[0], RPM)["f_o"]
    healthy = fft(capsys, out / "spindle.mcap", "--element", "2,2", "--start", str(SETTLE),
                  "--end", str(FAULT_AT - 0.1))
    assert "f_o" not in {p["label"] for p in healthy["peaks"]}, healthy["peaks"]
    faulty = fft(capsys, out / "spindle.mcap", "--element", "2,2", "--start",
                 str(FAULT_AT + 1.0))
    lines = [p for p in faulty["peaks"][:3] if p["label"] == "f_o"]  # slip spreads them
    assert lines, faulty["peaks"][:3]
    assert lines[0]["frequency_hz"] == pytest.approx(f_o, rel=0.01)
