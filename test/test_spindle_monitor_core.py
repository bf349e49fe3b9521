"""The live monitor without ROS (rotor_bearing_sim.monitoring.monitor): blocks of samples in,
statuses out, on synthetic signals whose answer is known (impulses at BPFO ringing a
resonance in noise: an outer-race fault; Gaussian noise: healthy), and every bad input: a WARN
naming it, never a fault status, and OK again once good data has filled the window."""
import math

import numpy as np
import pytest

from rotor_bearing_sim.config import ConfigError, SpindleConfig, to_yaml
from rotor_bearing_sim.envelope_analysis import SensorEnvelope, bearing_statuses
from rotor_bearing_sim.frequencies import CharacteristicFrequencies
from rotor_bearing_sim.monitoring import analysis
from rotor_bearing_sim.monitoring.monitor import (
    INDICATOR_COLUMNS,
    Monitor,
    SampleWindow,
    indicator_row,
)
from rotor_bearing_sim.monitoring.monitor_config import parse

FS = 25600.0
BLOCK = 2560  # samples per message at 10 Hz (the twin's)
SENSORS = ("left_x", "left_y", "right_x", "right_y")  # the default spindle's
#: characteristic frequencies (Hz) as spindle_config carries them (a 16-ball bearing at
#: 1000 rpm); written by hand, the monitor only reads them
FREQS = {"contact_angle_deg": 15.0, "f_s": 1000.0 / 60, "f_c": 7.15, "bpfo": 114.4,
         "bpfi": 152.3, "bsf": 55.5}


def spindle_config(speed_rpm: float = 1000.0, **changes: float) -> str:
    freqs = CharacteristicFrequencies.from_dict(
        {k: v * speed_rpm / 1000.0 if k != "contact_angle_deg" else v
         for k, v in {**FREQS, **changes}.items()})
    return to_yaml(SpindleConfig(speed_rpm=speed_rpm),
                   frequencies={"left": freqs, "right": freqs})


class Stream:
    """Blocks of the accelerometers topic: Gaussian noise on every sensor, optionally an
    impulse train at ``rate`` Hz (1 % random spacing, as slip gives) ringing 4 kHz (ζ 0.05)
    on the sensor ``faulty``."""

    def __init__(self, monitor: Monitor, fs: float = FS, seed: int = 1):
        self.monitor, self.fs, self.n, self.now = monitor, fs, 0, 100.0
        self.rng = np.random.default_rng(seed)
        self.faulty: str | None = None
        self.echo: tuple[str, float] | None = None  # (sensor, gain): the impulses seen there too
        self.rate = FREQS["bpfo"]
        self._impulses = np.cumsum(1.0 + 0.01 * self.rng.standard_normal(20000))

    def rows(self, n: int) -> np.ndarray:
        t = (self.n + np.arange(n)) / self.fs
        x = self.rng.normal(0.0, 1.0, (n, len(SENSORS)))
        if self.faulty is not None:
            wd, ring = 2 * math.pi * 4000.0, 0.01  # s: the ringing has decayed by then
            times = self._impulses / self.rate
            for t0 in times[(times > t[0] - ring) & (times < t[-1])]:
                tau = t - t0
                on = (tau >= 0.0) & (tau < ring)
                ringing = 20.0 * np.exp(-0.05 * wd * tau[on]) * np.sin(wd * tau[on])
                x[on, SENSORS.index(self.faulty)] += ringing
                if self.echo is not None:
                    x[on, SENSORS.index(self.echo[0])] += self.echo[1] * ringing
        return np.column_stack((t, x))

    def block(self, columns=("t", *SENSORS), rows=None, advance: bool = True) -> None:
        rows = self.rows(round(self.fs / 10)) if rows is None else rows
        self.monitor.feed(columns, rows, self.now)
        if advance:
            self.n += rows.shape[0]
            self.now += rows.shape[0] / self.fs

    def seconds(self, s: float) -> None:
        for _ in range(round(s * 10)):
            self.block()

    def update(self):
        return {b.name or "monitor": b for b in self.monitor.update(self.now).statuses}


def started(**params) -> tuple[Monitor, Stream]:
    monitor = Monitor(parse(params))
    monitor.set_spindle_config(spindle_config())
    return monitor, Stream(monitor)


def test_window_keeps_the_latest_samples_in_time_order():
    w = SampleWindow(7)
    pushed = np.arange(23.0)
    for part in np.split(pushed, [3, 4, 12, 14]):
        w.push(part, float(part[-1]))
    assert w.full and w.t_end == 22.0
    np.testing.assert_array_equal(w.latest(), pushed[-7:])


def test_outer_race_impulses_are_an_error_of_that_bearing():
    monitor, stream = started()
    stream.faulty = "left_y"
    stream.seconds(1.0)
    assert {s.level for s in stream.update().values()} == {"STALE"}  # filling
    stream.seconds(1.5)
    update = monitor.update(stream.now)
    left, right = update.statuses
    assert left.level == "ERROR" and left.message.startswith("left: outer race (BPFO 114.")
    assert left.values["sensor"] == "left_y"
    assert right.level == "OK", right.message
    rows = [indicator_row(r) for r in update.sensors]
    assert [r.name for r in update.sensors] == list(SENSORS)
    assert all(len(r) == len(INDICATOR_COLUMNS) for r in rows)
    assert rows[1][0] == pytest.approx((stream.n - 1) / FS)  # t: the window's last sample
    assert rows[1][INDICATOR_COLUMNS.index("bpfo_db")] >= 20.0
    assert update.spectra.shape == (update.frequency_hz.size, 4)
    top = 1.2 * (3 * FREQS["bpfi"] + FREQS["f_s"])
    assert update.frequency_hz[-1] <= top < update.frequency_hz[-1] + 2 * FS / (2 * FS)


def test_a_fault_much_weaker_on_the_other_bearing_is_taken_as_transmitted():
    """The left bearing's impulses also on right_x at a quarter of the amplitude (about −12 dB
    of envelope power): left ERROR; right at most WARN, naming left as the source."""
    monitor, stream = started()
    stream.faulty, stream.echo = "left_y", ("right_x", 0.25)
    stream.seconds(2.5)
    left, right = monitor.update(stream.now).statuses
    assert left.level == "ERROR", left.message
    assert float(right.values["bpfo_db"]) >= monitor.config.settings.thresholds.warn_db
    assert right.level == "WARN" and "likely transmitted from left" in right.message
    assert right.values["transmitted_from"] == "left"


def test_a_changed_signal_gets_a_new_band_at_once(monkeypatch):
    """With the periodic re-choice far away (band_updates 1000), a fault starting after the
    band was chosen on the healthy signal still gets its own band at the next update (the
    raw RMS and kurtosis changed): ERROR within one window."""
    calls = []
    original = analysis.fast_kurtogram
    monkeypatch.setattr(analysis, "fast_kurtogram",
                        lambda *a, **k: calls.append(1) or original(*a, **k))
    monitor, stream = started(band_updates=1000)
    stream.seconds(2.0)
    stream.update()
    stream.seconds(1.0)
    stream.update()
    healthy = len(calls)
    assert healthy == 4  # each sensor's first band, none again while nothing changes
    stream.faulty = "left_y"
    stream.seconds(2.0)
    left, right = monitor.update(stream.now).statuses
    assert left.level == "ERROR", left.message
    assert len(calls) == healthy + 1  # left_y only


def test_no_spindle_config_is_a_warning_naming_it():
    monitor = Monitor(parse({}))
    Stream(monitor).seconds(3.0)
    (status,) = monitor.update(200.0).statuses
    assert status.level == "WARN" and "no spindle_config on spindle_config" in status.message


def test_a_speed_of_zero_is_a_warning():
    monitor, stream = started()
    monitor.set_spindle_config(spindle_config(speed_rpm=0.0))
    stream.seconds(2.5)
    statuses = stream.update()
    assert {s.level for s in statuses.values()} == {"WARN"}
    assert "not turning" in statuses["left"].message


def recovers(stream: Stream) -> None:
    """Good data for a window and an update: OK for every bearing."""
    stream.seconds(2.1)
    statuses = stream.update()
    assert {s.level for s in statuses.values()} == {"OK"}, statuses


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_samples_warn_until_they_leave_the_window(bad):
    monitor, stream = started()
    stream.seconds(2.5)
    rows = stream.rows(BLOCK)
    rows[100:110, 1 + SENSORS.index("left_x")] = bad
    stream.block(rows=rows)
    stream.seconds(0.5)
    statuses = stream.update()
    assert statuses["left"].level == "WARN"
    assert "left_x: 10 samples NaN or infinite" in statuses["left"].message
    assert statuses["right"].level == "OK"
    recovers(stream)


def test_a_missing_column_warns_and_recovers():
    monitor, stream = started()
    stream.seconds(2.5)
    renamed = ("t", "left_q", *SENSORS[1:])
    for _ in range(5):
        stream.block(columns=renamed)
    statuses = stream.update()
    assert statuses["left"].level == "WARN"
    assert "column left_x missing from accelerometers" in statuses["left"].message
    assert statuses["right"].level == "OK"
    recovers(stream)


@pytest.mark.parametrize("columns, t, reason", [
    (("x", *SENSORS), None, "no column t"),
    (("t", *SENSORS), [0.0, 1.0, 1.0], "not finite and increasing"),
    (("t", *SENSORS), [0.0, 1.0, math.nan], "not finite and increasing"),
    (("t", *SENSORS), [0.0, 1.0, 3.0], "not evenly spaced"),
])
def test_an_unreadable_time_column_drops_the_message(columns, t, reason):
    monitor, stream = started()
    stream.seconds(2.5)
    rows = stream.rows(3)
    if t is not None:
        rows[:, 0] = t
    monitor.feed(columns, rows, stream.now)
    statuses = stream.update()
    assert {s.level for s in statuses.values()} == {"WARN"}
    assert "accelerometers: message dropped" in statuses["left"].message
    assert reason in statuses["left"].message
    recovers(stream)


def test_a_sample_rate_too_low_for_the_fault_bands_warns():
    monitor = Monitor(parse({}))
    monitor.set_spindle_config(spindle_config())
    stream = Stream(monitor, fs=1000.0)
    stream.seconds(3.0)
    statuses = stream.update()
    assert {s.level for s in statuses.values()} == {"WARN"}
    assert "sample rate 1000 Hz too low for the fault bands" in statuses["left"].message


def test_a_time_jump_restarts_the_windows():
    monitor, stream = started()
    stream.seconds(2.5)
    assert stream.update()["left"].level == "OK"
    stream.n += 10 * BLOCK  # e.g. a replay that loops, or samples lost
    stream.seconds(0.5)
    assert stream.update()["left"].level == "STALE"
    assert any("time jumps" in e for e in monitor.events)
    recovers(stream)


def test_new_frequencies_restart_the_windows_and_the_same_ones_keep_them():
    monitor, stream = started()
    stream.seconds(2.5)
    monitor.set_spindle_config(spindle_config())  # e.g. a fault parameter changed
    assert stream.update()["left"].level == "OK"
    monitor.set_spindle_config(spindle_config(speed_rpm=2000.0))
    stream.seconds(0.5)
    statuses = stream.update()
    assert statuses["left"].level == "STALE" and "collecting samples" in statuses[
        "left"].message
    recovers(stream)
    assert stream.update()["left"].values["speed_rpm"] == "2000"


def test_the_fault_bands_follow_the_speed():
    """Impulses at the BPFO of 2000 rpm: found once the configuration says 2000 rpm."""
    monitor, stream = started()
    monitor.set_spindle_config(spindle_config(speed_rpm=2000.0))
    stream.faulty, stream.rate = "left_x", 2 * FREQS["bpfo"]
    stream.seconds(2.5)
    left = stream.update()["left"]
    assert left.level == "ERROR" and left.values["fault"] == "bpfo"
    assert float(left.values["frequency_hz"]) == pytest.approx(stream.rate, rel=0.01)


def test_the_sensors_take_turns_for_the_kurtogram(monkeypatch):
    calls = []
    original = analysis.fast_kurtogram
    monkeypatch.setattr(analysis, "fast_kurtogram",
                        lambda *a, **k: calls.append(1) or original(*a, **k))
    monitor, stream = started(band_updates=4)
    per_update = []
    for _ in range(6):
        stream.seconds(1.0)
        before = len(calls)
        stream.update()
        per_update.append(len(calls) - before)
    assert per_update[:2] == [0, 4]  # filling, then every sensor's first band
    assert per_update[2:] == [1, 1, 1, 1]  # then one sensor an update (4 sensors, 4 updates)


def test_columns_choose_the_sensors_and_an_unknown_one_is_a_warning():
    monitor, stream = started(columns=["left_y", "bogus"])
    stream.seconds(2.5)
    update = monitor.update(stream.now)
    assert [r.name for r in update.sensors] == ["left_y"]
    assert update.spectra.shape[1] == 1
    (left,) = update.statuses  # right has no sensor among the columns
    assert left.level == "WARN" and "columns bogus are no sensors" in left.message


def test_bearings_given_by_parameters():
    """A real sensor topic: the bearing, its column and its fault orders as parameters, the
    speed changed at run time."""
    monitor = Monitor(parse({"topic": "vibration", "bearings.names": ["de"],
                             "bearings.de.columns": ["left_y"], "bearings.de.ftf": 0.429,
                             "bearings.de.bpfo": 6.864, "bearings.de.bpfi": 9.138,
                             "bearings.de.bsf": 3.33, "speed_rpm": 0.0}))
    stream = Stream(monitor)
    stream.faulty = "left_y"
    stream.seconds(2.5)
    assert "not turning" in stream.update()["de"].message
    monitor.set_speed(1000.0)  # BPFO = 6.864 × 16.67 Hz = 114.4 Hz
    stream.seconds(2.5)
    de = stream.update()["de"]
    assert de.level == "ERROR" and "outer race (BPFO 114." in de.message


@pytest.mark.parametrize("params, named", [
    ({"warn_db": 25.0}, "error_db"),
    ({"window_s": 0.0}, "window_s"),
    ({"bearings.names": ["de"]}, "bearings.de.columns"),
    ({"bearings.names": ["de"], "bearings.de.columns": ["t"], "bearings.de.ftf": 0.4,
      "bearings.de.bpfo": 3.0, "bearings.de.bpfi": 5.0, "bearings.de.bsf": 2.0},
     "bearings.de.columns"),
    ({"columns": ["left_x"], "bearings.names": ["de"], "bearings.de.columns": ["a"],
      "bearings.de.ftf": 0.4, "bearings.de.bpfo": 3.0, "bearings.de.bpfi": 5.0,
      "bearings.de.bsf": 2.0}, "columns"),
    ({"bogus": 1.0}, "bogus"),
])
def test_bad_parameters_are_one_error_naming_them(params, named):
    with pytest.raises(ConfigError, match=f"'{named}'"):
        parse(params)


# --- what the monitor added to the library ---------------------------------------------------
@pytest.mark.parametrize("n", [51200, 4097])
def test_the_power_spectrum_and_kurtosis_are_scipys(n):
    from scipy import signal, stats

    from rotor_bearing_sim.monitoring import indicators
    from rotor_bearing_sim.monitoring.envelope import power_spectrum

    x = np.random.default_rng(n).normal(size=n) ** 3 + 0.5
    f, s = power_spectrum(x, FS)
    f_ref, s_ref = signal.periodogram(x, FS, "hann", detrend="constant", scaling="spectrum")
    np.testing.assert_array_equal(f, f_ref)
    np.testing.assert_allclose(s, s_ref, rtol=1e-10, atol=1e-14 * s_ref.max())
    assert indicators(x).kurtosis == pytest.approx(stats.kurtosis(x, fisher=False), rel=1e-12)


def test_analyse_with_the_kurtogram_of_the_same_signal_is_the_same_analysis():
    from rotor_bearing_sim.monitoring import analyse

    stream = Stream(Monitor(parse({})))
    stream.faulty = "left_x"
    x = stream.rows(51200)[:, 1]
    freqs = CharacteristicFrequencies.from_dict(FREQS)
    fresh = analyse(x, FS, freqs)
    again = analyse(x, FS, freqs, kurtogram=fresh.kurtogram)
    assert again.levels == fresh.levels and again.assessment == fresh.assessment
    with pytest.raises(ValueError, match="sample rate 1500 Hz too low"):
        analyse(x[:4096], 1500.0, freqs)  # 3 BPFI + f_s = 474 Hz needs 1.9 kHz


def test_the_offline_analysis_applies_the_same_transmission_rule():
    """The window of the transmission test analysed as ``spindle_fft --envelope`` does it
    (envelope_analysis.bearing_statuses over the same samples): the same levels, and the
    right bearing capped at WARN naming left, as live."""
    monitor, stream = started(band_updates=1)
    stream.faulty, stream.echo = "left_y", ("right_x", 0.25)
    rows = stream.rows(round(2.0 * FS))
    monitor.feed(("t", *SENSORS), rows, stream.now)
    live = {s.name: s for s in monitor.update(stream.now).statuses}
    freqs = CharacteristicFrequencies.from_dict(FREQS)
    where = {s: s.split("_")[0] for s in SENSORS}
    sensors = [SensorEnvelope(s, where[s], analysis.analyse(rows[:, 1 + i], FS, freqs))
               for i, s in enumerate(SENSORS)]
    offline = bearing_statuses(sensors, {s: rows[:, 1 + i] for i, s in enumerate(SENSORS)},
                               FS, {"left": freqs, "right": freqs})
    assert offline["left"].assessment.status == live["left"].level == "ERROR"
    assert offline["right"].assessment.status == live["right"].level == "WARN"
    assert offline["right"].transmitted_from == live["right"].values["transmitted_from"] == "left"
    assert offline["right"].assessment.reason in live["right"].message
