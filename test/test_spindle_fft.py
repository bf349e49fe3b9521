"""spindle_fft and rotor_bearing_sim.logs on synthetic MCAP logs in the twin's layout, written
with mcap_ros2's writer (ros2msg schemas, CDR): JSON keys, lines from the recorded
spindle_config, PNGs, and one-line errors with exit code 2. ``--envelope`` on the housing
accelerometers of offline simulations of the default spindle (healthy, and with an outer-race
spall on the left bearing) written in the twin's layout: the spall's BPFO against theory at the
operating contact angle, the band given or the kurtogram's, dB plots."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from mcap_ros2.writer import Writer
from reference_lines import bearing_lines

from rotor_bearing_sim.cli import spindle_fft
from rotor_bearing_sim.config import load_config, to_yaml
from rotor_bearing_sim.interface import (
    ACCELEROMETERS,
    ARRAY_TYPE,
    CONFIG,
    MATRIX_LABELS,
    POSE,
    POSE_COLUMNS,
    STIFFNESS,
    STIFFNESS_COLUMNS,
    STIFFNESS_SAMPLES,
    STRING_TYPE,
    accelerometer_columns,
)
from rotor_bearing_sim.logs import LogError, McapLog, parse_element
from rotor_bearing_sim.model.spectra import decibels

SEP = "=" * 80
ARRAY_MSG = ("MultiArrayLayout layout\nfloat64[] data\n"
             f"{SEP}\nMSG: std_msgs/MultiArrayLayout\nMultiArrayDimension[] dim\n"
             f"uint32 data_offset\n{SEP}\nMSG: std_msgs/MultiArrayDimension\n"
             "string label\nuint32 size\nuint32 stride\n")
STRING_MSG = "string data\n"

RATE = 2000.0  # Hz, sample rate of the synthetic twin
#: the synthetic twin's overrides: RATE, with an RK4 step that resolves the 4 kHz housings
AT_RATE = [f"simulation.sample_rate:={RATE}", "simulation.steps_per_sample:=8"]
PUBLISH = 100.0  # Hz, array messages
MATRIX_RATE = 500.0  # Hz, stiffness messages
DURATION = 4.0  # s
A_S, A_O = 2.0e-6, 3.0e-7  # m, y amplitudes at f_s and f_o
K0, DK = 5.0e6, 4.0e4  # N/rad, K_35 mean and its f_o variation
T0_NS = 1_700_000_000_000_000_000


def _array(rows: np.ndarray, columns: str) -> dict:
    r, c = rows.shape
    return {"layout": {"dim": [{"label": "sample", "size": r, "stride": r * c},
                               {"label": columns, "size": c, "stride": c}], "data_offset": 0},
            "data": rows.ravel().tolist()}


def _matrix(m: np.ndarray) -> dict:
    return {"layout": {"dim": [{"label": MATRIX_LABELS, "size": 5, "stride": 25},
                               {"label": MATRIX_LABELS, "size": 5, "stride": 5}],
                       "data_offset": 0},
            "data": m.ravel().tolist()}


def write_log(path, cfg=None, namespace="", config=True, pose=True, stiffness=True,
              gap=False, chunk_size=1024 * 1024, stiffness_samples=False, tones=()):
    """A log of the twin: mass_center/pose with y = A_S sin 2πf_s t + A_O sin 2πf_o t (+ a
    sine of each (frequency, amplitude) of ``tones``) and x = A_S cos 2πf_s t, stiffness with
    K_35 = K0 + DK sin 2πf_o t, spindle_config."""
    cfg = cfg or load_config(overrides=[*AT_RATE])
    fr = bearing_lines(cfg.bearings[0], cfg.speed_rpm)  # closed form, not the model's
    f_s, f_o = fr["f_s"], fr["f_o"]
    n = int(DURATION * RATE)
    t = np.arange(n) / RATE
    if gap:
        t[n // 2:] += 0.05
    y = A_S * np.sin(2 * math.pi * f_s * t) + A_O * np.sin(2 * math.pi * f_o * t) - 2.3e-7
    for f, a in tones:
        y += a * np.sin(2 * math.pi * f * t)
    x = A_S * np.cos(2 * math.pi * f_s * t)
    rows = np.column_stack([t, x, y, np.zeros(n), np.zeros(n), np.zeros(n)])
    with open(path, "wb") as f:
        w = Writer(f, chunk_size=chunk_size)
        arr = w.register_msgdef(ARRAY_TYPE, ARRAY_MSG)
        txt = w.register_msgdef(STRING_TYPE, STRING_MSG)
        if config:
            w.write_message(f"{namespace}/{CONFIG}", txt, {"data": to_yaml(cfg)},
                            log_time=T0_NS, publish_time=T0_NS)
        per = int(RATE / PUBLISH)
        for k in range(0, n, per) if pose else ():
            ns = T0_NS + int(round((t[k] + 1.0 / PUBLISH) * 1e9))
            w.write_message(f"{namespace}/{POSE}", arr,
                            _array(rows[k:k + per], POSE_COLUMNS),
                            log_time=ns, publish_time=ns)
        for k in range(int(DURATION * MATRIX_RATE)) if stiffness else ():
            tk = k / MATRIX_RATE
            m = np.diag([1e7, 1e7, 2e6, 3e4, 3e4])
            m[2, 4] = m[4, 2] = K0 + DK * math.sin(2 * math.pi * f_o * tk)
            ns = T0_NS + int(round(tk * 1e9))
            w.write_message(f"{namespace}/{STIFFNESS}", arr, _matrix(m), log_time=ns + 1000,
                            publish_time=ns)
        if stiffness_samples:  # K^cg in the sample layout, timed by simulation time
            k35 = K0 + DK * np.sin(2 * math.pi * f_o * t)
            cols = STIFFNESS_COLUMNS.split(",")
            table = np.zeros((n, 26))
            table[:, 0] = t
            table[:, cols.index("k35")] = table[:, cols.index("k53")] = k35
            for k in range(0, n, per):
                ns = T0_NS + int(round((t[k] + 1.0 / PUBLISH) * 1e9))
                w.write_message(f"{namespace}/{STIFFNESS_SAMPLES}", arr,
                                _array(table[k:k + per], ",".join(cols)), log_time=ns,
                                publish_time=ns)
        w.finish()
    return f_s, f_o


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    path = tmp_path_factory.mktemp("fft") / "twin.mcap"
    f_s, f_o = write_log(path, namespace="/spindle")
    return str(path), f_s, f_o


def run_json(capsys, *argv):
    assert spindle_fft.main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_pose_spectrum_json(log, capsys):
    path, f_s, f_o = log
    res = run_json(capsys, path, "--topic", POSE, "--column", "y")
    for key in ("frequency_resolution_hz", "peaks", "characteristic_frequencies_hz"):
        assert key in res
    assert res["topic"] == f"/spindle/{POSE}"
    assert res["frequency_resolution_hz"] == pytest.approx(1.0 / DURATION)
    assert res["sample_rate_hz"] == pytest.approx(RATE)
    lines = res["characteristic_frequencies_hz"]
    reference = bearing_lines(load_config().bearings[0], 1000.0)
    assert f_o == pytest.approx(114.4, abs=0.01)  # Table 6 geometry at 1000 rpm
    for name, f in reference.items():
        assert lines[name] == pytest.approx(f, rel=1e-12), name
    assert lines["2f_o"] == pytest.approx(2 * f_o) and lines["f_o-2f_s"] == pytest.approx(
        f_o - 2 * f_s) and lines["f_o+f_s"] == pytest.approx(f_o + f_s)
    for name in ("2f_s", "f_n1"):
        assert name in lines
    assert all(set(p) == {"frequency_hz", "amplitude", "label"} for p in res["peaks"])
    top = res["peaks"][:2]
    assert [p["label"] for p in top] == ["f_s", "f_o"]
    assert top[0]["amplitude"] == pytest.approx(A_S, rel=0.01)
    assert top[1]["amplitude"] == pytest.approx(A_O, rel=0.01)
    assert abs(top[0]["frequency_hz"] - f_s) < res["frequency_resolution_hz"]


def test_natural_frequencies_from_recorded_config(log, capsys):
    path, _, _ = log
    res = run_json(capsys, path)
    modes = res["natural_modes"]
    assert [m["kind"] for m in modes] == ["axial"] + ["lateral"] * 4
    lines = res["characteristic_frequencies_hz"]
    assert all(lines[m["name"]] == m["frequency_hz"] for m in modes
               if m["frequency_hz"] <= RATE / 2)
    assert "f_n2" not in lines  # the lateral modes near 1 kHz are above Nyquist here
    assert 300.0 < lines["f_n1"] < 600.0  # the axial mode near 428 Hz at 1000 rpm


def test_speed_from_recorded_config(tmp_path, capsys):
    """Lines follow the recorded speed, not the default configuration."""
    cfg = load_config(overrides=[*AT_RATE, "speed_rpm:=1500.0"])
    path = tmp_path / "fast.mcap"
    f_s, f_o = write_log(path, cfg)
    res = run_json(capsys, str(path))
    assert res["speed_rpm"] == 1500.0
    assert res["characteristic_frequencies_hz"]["f_s"] == pytest.approx(25.0)
    assert [p["label"] for p in res["peaks"][:2]] == ["f_s", "f_o"]


def test_stiffness_element(log, capsys):
    path, f_s, f_o = log
    res = run_json(capsys, path, "--element", "3,5")
    assert res["signal"] == "K_35" and res["unit"] == "N/rad"
    assert res["time_source"] == "publish_time"
    assert res["sample_rate_hz"] == pytest.approx(MATRIX_RATE)
    top = res["peaks"][0]
    assert top["label"] == "f_o"
    assert top["amplitude"] == pytest.approx(DK, rel=0.01)
    by_name = run_json(capsys, path, "--topic", STIFFNESS, "--element", "theta_y,z")
    assert by_name["peaks"][0]["amplitude"] == pytest.approx(top["amplitude"])


def test_stiffness_samples_preferred(tmp_path, capsys):
    """With the twin's stiffness/samples series recorded, --element reads it in simulation
    time at the full sample rate (no aliasing of f_o by the message rate)."""
    path = tmp_path / "samples.mcap"
    f_s, f_o = write_log(path, stiffness_samples=True)
    res = run_json(capsys, str(path), "--element", "3,5")
    assert res["topic"] == f"/{STIFFNESS_SAMPLES}" and res["signal"] == "K_35"
    assert res["unit"] == "N/rad" and res["time_source"] == "t"
    assert res["sample_rate_hz"] == pytest.approx(RATE)
    assert res["peaks"][0]["label"] == "f_o"
    assert res["peaks"][0]["amplitude"] == pytest.approx(DK, rel=0.01)
    matrix = run_json(capsys, str(path), "--topic", STIFFNESS, "--element", "3,5")
    assert matrix["time_source"] == "publish_time"


def test_window(log, capsys):
    path, _, _ = log
    res = run_json(capsys, path, "--start", "1", "--end", "3")
    assert res["start_s"] == pytest.approx(1.0) and res["end_s"] == pytest.approx(3.0)
    assert res["samples"] == int(2 * RATE) + 1
    assert res["frequency_resolution_hz"] == pytest.approx(RATE / res["samples"])


def test_text_output(log, capsys):
    path, _, _ = log
    assert spindle_fft.main([path]) == 0
    out = capsys.readouterr().out
    assert "resolution 0.25 Hz" in out and "f_s" in out and "1000 rpm" in out


def test_without_config(tmp_path, capsys):
    path = tmp_path / "bare.mcap"
    write_log(path, config=False)
    assert spindle_fft.main([str(path), "--json"]) == 0
    captured = capsys.readouterr()
    res = json.loads(captured.out)
    assert res["characteristic_frequencies_hz"] == {}
    assert all(p["label"] == "" for p in res["peaks"])
    assert "no spindle_config" in captured.err


def _png_ok(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image as mpimg

    img = mpimg.imread(str(path))
    assert img.shape[0] > 400 and img.shape[1] > 800
    # non-trivial: many distinct colours, not a blank canvas
    assert len(np.unique(img[..., :3].reshape(-1, 3), axis=0)) > 50
    return img


def test_every_harmonic_present_is_named(tmp_path, capsys):
    """A tone at 7 f_o (closed form), beyond the listed harmonics, is named 7f_o."""
    cfg = load_config(overrides=[*AT_RATE])
    f_o = bearing_lines(cfg.bearings[0], cfg.speed_rpm)["f_o"]
    path = tmp_path / "seventh.mcap"
    write_log(path, cfg, tones=[(7 * f_o, A_O)])
    res = run_json(capsys, str(path))
    seventh = [p for p in res["peaks"] if abs(p["frequency_hz"] - 7 * f_o) < 0.5]
    assert [p["label"] for p in seventh] == ["7f_o"]
    assert res["characteristic_frequencies_hz"]["7f_o"] == pytest.approx(7 * f_o, rel=1e-4)


def test_a_line_smeared_by_cage_slip_is_one_named_peak(tmp_path, capsys):
    """With 1 % cage slip the bearing lines spread by about ±2 % (the cage speed's ±2σ): tones
    within 1 % of 7 f_o are one peak, named 7f_o, and the next peaks are other lines."""
    cfg = load_config(overrides=[*AT_RATE,
                                 "bearings.left.faults.cage_slip:=0.01",
                                 "bearings.right.faults.cage_slip:=0.01"])
    f_o = bearing_lines(cfg.bearings[0], cfg.speed_rpm)["f_o"]
    path = tmp_path / "smeared.mcap"
    spread = (-0.008, -0.005, -0.002, 0.0, 0.003, 0.006, 0.009)
    write_log(path, cfg, tones=[(7 * f_o * (1 + d), A_O) for d in spread])
    res = run_json(capsys, str(path))
    near = [p for p in res["peaks"] if abs(p["frequency_hz"] / (7 * f_o) - 1) < 0.011]
    assert len(near) == 1 and near[0]["label"] == "7f_o"
    assert [p["label"] for p in res["peaks"][:3]] == ["f_s", "7f_o", "f_o"]


@pytest.mark.slow
def test_plots(log, tmp_path, capsys):
    path, _, _ = log
    out = tmp_path / "pose.png"
    assert spindle_fft.main([path, "--plot", str(out), "--orbit", "--spectrogram",
                             "--log-amplitude"]) == 0
    full = _png_ok(out)
    k35 = tmp_path / "k35.png"
    assert spindle_fft.main([path, "--element", "3,5", "--plot", str(k35)]) == 0
    plain = _png_ok(k35)
    assert full.shape[0] > plain.shape[0]  # the spectrogram adds a panel
    capsys.readouterr()


@pytest.mark.parametrize("argv, fragment", [
    (["missing.mcap"], "no such file"),
    (["{log}", "--topic", "nope"], "no topic 'nope'"),
    (["{log}", "--column", "w"], "no column 'w'"),
    (["{log}", "--element", "6,1"], "--element '6,1'"),
    (["{log}", "--element", "1"], "--element '1'"),
    (["{log}", "--element", "x,phi"], "'phi'"),
    (["{log}", "--topic", POSE, "--element", "1,1"], "not a matrix topic"),
    (["{log}", "--topic", STIFFNESS, "--column", "y"], "not a sample array"),
    (["{log}", "--topic", CONFIG], f"not {ARRAY_TYPE}"),
    (["{log}", "--start", "3", "--end", "2"], "--start 3 must be below --end 2"),
    (["{log}", "--start", "10"], "start/end window [10, "),
    (["{log}", "--orbit"], "--orbit needs --plot"),
    (["{log}", "--element", "1,1", "--plot", "{tmp}/k.png", "--orbit"], "--orbit"),
    (["{log}", "--plot", "/nonexistent/dir/x.png"], "does not exist"),
    (["{log}", "--column", "y", "--element", "1,1"], "not allowed with"),
    (["{log}", "--peaks", "0"], "--peaks"),
    (["{log}", "--start", "nan"], "not finite"),
    (["{log}", "--spectrogram", "--plot", "{tmp}/s.png", "--segment", "100"], "--segment"),
])
def test_bad_arguments(log, tmp_path, capsys, argv, fragment):
    argv = [a.format(log=log[0], tmp=tmp_path) for a in argv]
    assert spindle_fft.main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("spindle_fft: error: ")
    assert fragment in lines[0]
    assert captured.out == ""


@pytest.mark.slow
def test_console_script_error_is_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "rotor_bearing_sim.cli.spindle_fft",
                           str(tmp_path / "absent.mcap"), "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip().splitlines() == [
        f"spindle_fft: error: {tmp_path / 'absent.mcap'}: no such file or directory"]


def test_not_an_mcap(tmp_path, capsys):
    bad = tmp_path / "bad.mcap"
    bad.write_text("hello")
    assert spindle_fft.main([str(bad)]) == 2
    assert "not an MCAP file" in capsys.readouterr().err


def test_gap_in_samples(tmp_path, capsys):
    path = tmp_path / "gap.mcap"
    write_log(path, gap=True)
    assert spindle_fft.main([str(path)]) == 2
    assert "not uniform" in capsys.readouterr().err
    assert spindle_fft.main([str(path), "--end", "1.9", "--json"]) == 0


def test_topic_resolution(tmp_path, capsys):
    path = tmp_path / "plain.mcap"
    write_log(path)
    log = McapLog(path)
    assert log.resolve(POSE) == f"/{POSE}"
    assert log.config_topic(f"/{POSE}") == f"/{CONFIG}"
    two = tmp_path / "two.mcap"
    with open(two, "wb") as f:
        w = Writer(f)
        arr = w.register_msgdef(ARRAY_TYPE, ARRAY_MSG)
        for ns in ("/a", "/b"):
            w.write_message(f"{ns}/{POSE}", arr, _array(np.zeros((1, 6)), POSE_COLUMNS),
                            log_time=T0_NS, publish_time=T0_NS)
        w.finish()
    assert spindle_fft.main([str(two)]) == 2
    assert "ambiguous" in capsys.readouterr().err
    assert McapLog(two).resolve(f"/b/{POSE}") == f"/b/{POSE}"


def test_truncated_log(tmp_path, capsys):
    """A recording cut short (no summary, partial last chunk) still gives its complete
    messages."""
    path = tmp_path / "full.mcap"
    write_log(path, stiffness=False, chunk_size=32 * 1024)
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.7)])
    log = McapLog(cut)
    rows = log.array(POSE)
    assert log.truncated
    assert 0 < len(rows.data) < DURATION * RATE
    assert np.all(np.diff(rows.t) > 0)


def test_split_recording_directory(tmp_path, capsys):
    """A bag directory of numbered files reads as one log."""
    folder = tmp_path / "bag"
    folder.mkdir()
    whole = tmp_path / "whole.mcap"
    write_log(whole, stiffness=False)
    rows = McapLog(whole).array(POSE).data
    half = len(rows) // 2
    for i, part in enumerate((rows[:half], rows[half:])):
        with open(folder / f"spindle_{i}.mcap", "wb") as f:
            w = Writer(f)
            arr = w.register_msgdef(ARRAY_TYPE, ARRAY_MSG)
            if i == 0:
                txt = w.register_msgdef(STRING_TYPE, STRING_MSG)
                w.write_message(f"/{CONFIG}", txt, {"data": to_yaml(load_config(
                    overrides=[*AT_RATE]))}, log_time=T0_NS)
            for k in range(0, len(part), 20):
                ns = T0_NS + int(part[k, 0] * 1e9)
                w.write_message(f"/{POSE}", arr,
                                _array(part[k:k + 20], POSE_COLUMNS),
                                log_time=ns, publish_time=ns)
            w.finish()
    log = McapLog(folder)
    assert len(log.files) == 2
    assert np.array_equal(log.array(POSE).data, rows)
    res = run_json(capsys, str(folder))
    assert res["samples"] == len(rows) and res["peaks"][0]["label"] == "f_s"


def test_logs_api(log):
    path, _, _ = log
    lg = McapLog(path)
    assert lg.topics[f"/spindle/{STIFFNESS}"] == ARRAY_TYPE
    pose = lg.array(POSE)
    assert pose.columns == ("t", "x", "y", "z", "theta_x", "theta_y")
    assert pose.data.shape == (int(DURATION * RATE), 6)
    assert np.allclose(np.diff(pose.t), 1.0 / RATE)
    k = lg.matrices(STIFFNESS)
    assert k.matrices.shape == (int(DURATION * MATRIX_RATE), 5, 5)
    assert k.t[0] == 0.0 and k.t[-1] == pytest.approx((len(k.t) - 1) / MATRIX_RATE)
    assert np.array_equal(k.element(*parse_element("3,5")), k.matrices[:, 2, 4])
    (when, cfg), = lg.configs(near=f"/spindle/{POSE}")
    assert cfg.speed_rpm == 1000.0 and cfg.simulation.sample_rate == RATE
    with pytest.raises(LogError, match="no column"):
        pose.column("q")


@pytest.mark.slow
def test_analysis_as_a_library(log, tmp_path):
    """log_analysis.analyse takes plain arguments (what spindle_demo calls) and returns the
    arrays, the named peaks and the orbit; plots.spectrum_png draws it."""
    from rotor_bearing_sim import log_analysis, plots

    path, f_s, f_o = log
    res = log_analysis.analyse(path, start_s=1.0, end_s=3.0)
    assert (res.topic, res.signal, res.unit, res.time_source) == (f"/spindle/{POSE}", "y", "m",
                                                                   "t")
    assert res.samples == int(2 * RATE) + 1 and res.t[0] == pytest.approx(1.0)
    assert res.frequency_resolution_hz == pytest.approx(RATE / res.samples)
    assert [p.label for p in res.peaks[:2]] == ["f_s", "f_o"]
    assert res.peaks[0].amplitude == pytest.approx(A_S, rel=0.01)
    x, y = res.orbit
    assert x.shape == y.shape == res.t.shape
    assert np.array_equal(y, res.values)
    assert np.allclose(x, A_S * np.cos(2 * math.pi * f_s * res.t))
    assert res.as_dict()["peaks"][0]["label"] == "f_s" and res.warnings == []
    k35 = log_analysis.analyse(McapLog(path), element="3,5")
    assert (k35.signal, k35.unit, k35.orbit) == ("K_35", "N/rad", None)
    png = tmp_path / "y.png"
    plots.spectrum_png(res, str(png), orbit=True, spectrogram=True)
    _png_ok(png)
    with pytest.raises(ValueError, match="orbit"):
        plots.spectrum_png(k35, str(tmp_path / "k.png"), orbit=True)
    with pytest.raises(LogError, match="start/end window"):
        log_analysis.analyse(path, start_s=10.0)


# --- --envelope: the condition monitor's analysis of a log --------------------------------------
SPALL = ["bearings.left.faults.outer_race.depth:=2.0e-5",
         "bearings.left.faults.outer_race.width:=1.0e-3",
         "bearings.left.faults.outer_race.position_deg:=270.0"]
ENV_START, ENV_DURATION = 0.5, 2.0  # s: past the start-up transient, the monitor's window_s


def write_accelerometer_log(path, overrides=(), seconds=2.6, frequencies=True):
    """The twin's accelerometers (an offline run of the default spindle) and its
    spindle_config (with or without the characteristic_frequencies block) as the twin
    publishes them: 0.1 s per message."""
    from rotor_bearing_sim.model.dynamics import Simulator

    cfg = load_config(None, list(overrides))
    sim = Simulator(cfg)
    s = sim.run(int(seconds * sim.sample_rate))
    rows = np.column_stack([s.t, s.accelerometers])
    columns = accelerometer_columns(sim.accelerometer_names)
    blocks = sim.rotor.operating_frequencies(cfg.speed_rpm) if frequencies else None
    with open(path, "wb") as f:
        w = Writer(f)
        arr = w.register_msgdef(ARRAY_TYPE, ARRAY_MSG)
        txt = w.register_msgdef(STRING_TYPE, STRING_MSG)
        w.write_message(f"/{CONFIG}", txt, {"data": to_yaml(cfg, frequencies=blocks)},
                        log_time=T0_NS, publish_time=T0_NS)
        per = int(0.1 * sim.sample_rate)
        for k in range(0, len(rows), per):
            ns = T0_NS + int(round((rows[k, 0] + 0.1) * 1e9))
            w.write_message(f"/{ACCELEROMETERS}", arr, _array(rows[k:k + per], columns),
                            log_time=ns, publish_time=ns)
        w.finish()
    return cfg, s


@pytest.fixture(scope="module")
def faulty(tmp_path_factory):
    path = tmp_path_factory.mktemp("envelope") / "faulty.mcap"
    cfg, samples = write_accelerometer_log(path, SPALL)
    return str(path), cfg, samples


def envelope_json(capsys, path, *argv):
    return run_json(capsys, path, "--envelope", "--start", str(ENV_START), "--duration",
                    str(ENV_DURATION), *argv)


def test_envelope_finds_the_outer_race_spall(faulty, capsys):
    """The left bearing's status names its outer race, BPFO ≥ 10 dB above the floor within
    1 % of theory's BPFO at the operating contact angle α_p (closed form, the angle the
    recorded spindle_config states, above the free angle α_o as preload makes it)."""
    path, cfg, _ = faulty
    res = envelope_json(capsys, path)
    assert res["topic"] == f"/{ACCELEROMETERS}" and res["band"] == "kurtogram"
    assert res["samples"] == int(ENV_DURATION * cfg.simulation.sample_rate)
    assert res["frequencies_source"] == "spindle_config"
    recorded = res["characteristic_frequencies_hz"]["left"]
    alpha_o = math.radians(cfg.bearings[0].contact_angle_deg)
    alpha_p = math.radians(recorded["contact_angle_deg"])
    assert alpha_o < alpha_p < alpha_o + math.radians(5.0)
    theory = bearing_lines(cfg.bearings[0], cfg.speed_rpm, alpha_p)
    assert recorded["bpfo"] == pytest.approx(theory["f_o"], rel=1e-9)
    left = res["bearings"]["left"]
    assert left["status"] in ("WARN", "ERROR") and left["fault"] == "bpfo", left
    assert left["level_db"] >= 10.0 and "outer race (BPFO" in left["reason"]
    assert left["frequency_hz"] == pytest.approx(theory["f_o"], rel=0.01)
    assert {s["column"]: s["bearing"] for s in res["sensors"]} == {
        "left_x": "left", "left_y": "left", "right_x": "right", "right_y": "right"}


def test_envelope_levels_are_the_monitor_library_s_over_the_window(faulty, capsys):
    """The levels are monitoring.analyse's with its default settings over the samples
    t ∈ [start, start + duration), the call and window the spindle_monitor node makes."""
    from rotor_bearing_sim.frequencies import CharacteristicFrequencies
    from rotor_bearing_sim.monitoring import analyse

    path, cfg, samples = faulty
    res = envelope_json(capsys, path)
    fs = cfg.simulation.sample_rate
    i0 = int(round(ENV_START * fs))
    block = res["characteristic_frequencies_hz"]["left"]
    freqs = CharacteristicFrequencies.from_dict(block)
    x = samples.accelerometers[i0:i0 + int(ENV_DURATION * fs), 1]  # left_y
    direct = analyse(x, fs, freqs)
    sensor = next(s for s in res["sensors"] if s["column"] == "left_y")
    assert sensor["band_hz"] == pytest.approx(list(direct.band_hz))
    for key, level in direct.levels.items():
        assert sensor["levels_db"][key] == pytest.approx(level.level_db, abs=1e-9)


def test_envelope_of_a_healthy_spindle_is_ok(tmp_path, capsys):
    path = tmp_path / "healthy.mcap"
    write_accelerometer_log(path)
    res = envelope_json(capsys, str(path))
    assert {b: s["status"] for b, s in res["bearings"].items()} == {"left": "OK", "right": "OK"}


def test_envelope_band_given(faulty, capsys):
    """--band demodulates that band on every sensor (around the 4 kHz housing resonance: the
    spall's BPFO is still the left bearing's highest band)."""
    path, _, _ = faulty
    res = envelope_json(capsys, path, "--band", "2500", "5500")
    assert res["band"] == "given"
    assert all(s["band_hz"] == [2500.0, 5500.0] for s in res["sensors"])
    left = next(s for s in res["sensors"] if s["column"] == "left_y")
    assert max(left["levels_db"], key=left["levels_db"].get) == "bpfo"
    assert left["peaks_hz"]["bpfo"] == pytest.approx(
        res["characteristic_frequencies_hz"]["left"]["bpfo"], rel=0.01)


def test_kurtogram_is_the_default_band(faulty, capsys):
    path, _, _ = faulty
    assert envelope_json(capsys, path, "--kurtogram") == envelope_json(capsys, path)


def test_envelope_columns_and_bearing(faulty, capsys):
    path, _, _ = faulty
    res = envelope_json(capsys, path, "--column", "left_y,right_y")
    assert [s["column"] for s in res["sensors"]] == ["left_y", "right_y"]
    one = envelope_json(capsys, path, "--column", "right_y", "--bearing", "left")
    assert list(one["bearings"]) == ["left"] and one["sensors"][0]["bearing"] == "left"


def test_envelope_frequencies_from_the_model_without_the_block(tmp_path, faulty, capsys):
    """A log whose spindle_config carries no characteristic frequencies: the model's, from the
    recorded configuration, the same values."""
    path = tmp_path / "old.mcap"
    write_accelerometer_log(path, SPALL, seconds=1.0, frequencies=False)
    old = run_json(capsys, str(path), "--envelope")
    new = run_json(capsys, faulty[0], "--envelope", "--end", "1.0")
    assert old["frequencies_source"] == "model"
    for b, block in new["characteristic_frequencies_hz"].items():
        for k, v in block.items():
            assert old["characteristic_frequencies_hz"][b][k] == pytest.approx(v, rel=1e-12)


@pytest.mark.slow
def test_envelope_text_and_plots(faulty, tmp_path, capsys):
    path, _, _ = faulty
    db, linear = tmp_path / "db.png", tmp_path / "linear.png"
    args = [path, "--envelope", "--start", str(ENV_START), "--duration", str(ENV_DURATION)]
    assert spindle_fft.main([*args, "--plot", str(db)]) == 0
    out = capsys.readouterr().out
    assert "BPFO dB" in out and "left: " in out and "outer race (BPFO" in out
    assert spindle_fft.main([*args, "--plot", str(linear), "--no-db"]) == 0
    capsys.readouterr()
    assert not np.array_equal(_png_ok(db), _png_ok(linear))


@pytest.mark.slow
def test_db_amplitude_spectrum(log, tmp_path, capsys):
    path, _, _ = log
    out = tmp_path / "db.png"
    assert spindle_fft.main([path, "--plot", str(out), "--db"]) == 0
    _png_ok(out)
    capsys.readouterr()


def test_decibels():
    """20 log10 of amplitude ratios, 10 log10 of power ratios."""
    assert decibels([10.0, 1.0, 0.1], 1.0) == pytest.approx([20.0, 0.0, -20.0])
    assert decibels([100.0, 2.0], 2.0, power=True) == pytest.approx(
        [10 * math.log10(50.0), 0.0])
    assert decibels([0.0], 1.0)[0] == -300.0
    with pytest.raises(ValueError, match="reference"):
        decibels([1.0], 0.0)


@pytest.mark.parametrize("argv, fragment", [
    (["{faulty}", "--envelope", "--band", "5000", "3000"], "--band 5000 3000"),
    (["{faulty}", "--envelope", "--band", "1000", "20000"], "half the sample rate"),
    (["{faulty}", "--band", "1000", "2000"], "--band needs --envelope"),
    (["{faulty}", "--kurtogram"], "--kurtogram needs --envelope"),
    (["{faulty}", "--envelope", "--band", "1", "2", "--kurtogram"], "not allowed with"),
    (["{faulty}", "--envelope", "--element", "3,5"], "--element: not with --envelope"),
    (["{faulty}", "--envelope", "--bearing", "middle"], "--bearing 'middle'"),
    (["{faulty}", "--envelope", "--column", "left_z"], "no column 'left_z'"),
    (["{faulty}", "--envelope", "--start", "2.5"], "too short"),
    (["{faulty}", "--envelope", "--start", "2.595"], "needs 256"),
    (["{faulty}", "--envelope", "--db"], "--db needs --plot"),
    (["{faulty}", "--topic", ACCELEROMETERS, "--column", "left_y", "--duration", "1"],
     "--duration: only with --envelope"),
    (["{log}", "--envelope"], "no topic 'accelerometers'"),
    (["{log}", "--envelope", "--topic", POSE, "--column", "y"], "give --bearing"),
])
def test_bad_envelope_arguments(log, faulty, capsys, argv, fragment):
    argv = [a.format(log=log[0], faulty=faulty[0]) for a in argv]
    assert spindle_fft.main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("spindle_fft: error: "), captured.err
    assert fragment in lines[0]
    assert captured.out == ""
