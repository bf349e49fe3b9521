"""Bearing faults against theory: the characteristic frequencies of the squared envelope
spectrum of the faulty bearing's housing accelerometer (Randall & Antoni, MSSP 25 (2011)
485-520), Wardle's waviness rules (Proc IMechE 202 (1988) 305-312), and today's results for a
healthy bearing (a run of the model before the faults existed, test/data).

The spindle is the default (grinding spindle of Table 6) at 1000 rpm with gravity, cage slip 1 %
on both bearings and accelerometer noise; a spall 1 mm wide, 20 µm deep, on the left bearing.
Envelope: band 2.5-5.5 kHz around the 4 kHz housing resonance, the squared-envelope power
spectra of 1-s segments averaged (1 Hz resolution) with ``rotor_bearing_sim.monitoring``."""
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from rotor_bearing_sim.config import (
    BearingFaults,
    ConfigError,
    RaceSpall,
    default_accelerometers,
    load_config,
)
from rotor_bearing_sim.model import Bearing
from rotor_bearing_sim.model.dynamics import Simulator
from rotor_bearing_sim.monitoring import (
    FaultFrequencies,
    band_pass,
    envelope_spectrum,
    fault_levels,
    indicators,
)

sys.path.insert(0, str(Path(__file__).parent))
from healthy_reference import FIXTURE, reference_run  # noqa: E402

BAND = (2500.0, 5500.0)  # Hz, around the default housing resonance
SPALL = ["bearings.left.faults.{}.depth:=2.0e-5", "bearings.left.faults.{}.width:=1.0e-3"]
SLIP = ["bearings.left.faults.cage_slip:=0.01", "bearings.right.faults.cage_slip:=0.01"]


def simulate(overrides, seconds, rpm=1000.0, wrench=(0.0, 0.0, 0.0, 0.0, 0.0), settle=0.2):
    cfg = load_config(None, [f"speed_rpm:={rpm}"] + list(overrides))
    sim = Simulator(cfg, accelerometers=default_accelerometers([b.name for b in cfg.bearings]))
    sim.wrench = wrench
    fs = cfg.simulation.sample_rate
    sim.run(int(settle * fs))
    return sim, sim.run(int(seconds * fs))


def frequencies(sim, rpm=1000.0, bearing=0):
    cf = sim.rotor.bearings[bearing].operating_frequencies(rpm)
    return FaultFrequencies(cf.shaft, cf.cage, cf.bpfo, cf.bpfi, cf.bsf)


def averaged_envelope(x, fs, segment=1.0):
    """(f, S): the squared envelope spectra of consecutive segments, averaged."""
    n = int(segment * fs)
    spectra = [envelope_spectrum(x[i:i + n], fs, band=BAND) for i in range(0, x.size - n + 1, n)]
    return spectra[0].f, np.mean([s.S for s in spectra], axis=0)


def line_db(f, S, centre, floor, tolerance=0.01):
    """The peak within ± tolerance (at least ±1.5 Hz) of ``centre`` over ``floor``, dB, and
    its frequency."""
    window = np.flatnonzero(np.abs(f - centre) <= max(tolerance * centre, 1.5))
    i = window[np.argmax(S[window])]
    return 10.0 * math.log10(S[i] / floor), f[i]


def accelerometer(sim, samples, name):
    return samples.accelerometers[:, sim.accelerometer_names.index(name)]


# --- a healthy bearing is today's model ----------------------------------------------------------
def test_a_healthy_bearing_gives_todays_results():
    """Against the fixture made by the model before the faults existed (same scenario)."""
    ref = np.load(Path(__file__).parent / "data" / FIXTURE)
    new = reference_run()
    for key in ref.files:
        scale = np.max(np.abs(ref[key]))
        assert np.max(np.abs(new[key] - ref[key])) <= 1e-12 * scale, key


# --- configuration -------------------------------------------------------------------------------
@pytest.mark.parametrize("override, message", [
    ("bearings.left.faults.outer_race.profile:=square",
     "parameter 'bearings.left.faults.outer_race.profile' = 'square': must be one of "
     "rectangular, half_sine"),
    ("bearings.left.faults.outer_race.depth:=-1.0e-6",
     "parameter 'bearings.left.faults.outer_race.depth' = -1e-06"),
    ("bearings.left.faults.ball.index:=17", "parameter 'bearings.left.faults.ball.index' = 17"),
    ("bearings.left.faults.outer_waviness.orders:=[17, 2.5]",
     "parameter 'bearings.left.faults.outer_waviness.orders' = [17, 2.5]: must be a list of "
     "integers"),
    ("bearings.left.faults.outer_waviness.orders:=[17]",
     "orders, amplitudes and phases_deg need one entry per order"),
    ("bearings.left.faults.ball_diameter_deviations:=[1.0e-6, 0.0]",
     "must have one entry per ball (16)"),
    ("bearings.left.faults.cage_slip:=0.5", "parameter 'bearings.left.faults.cage_slip' = 0.5"),
    ("bearings.left.faults.spall.depth:=1.0e-5",
     "unknown parameter 'bearings.left.faults.spall.depth'"),
])
def test_bad_fault_parameters_are_named(override, message):
    with pytest.raises(ConfigError) as err:
        load_config(None, [override])
    assert message in str(err.value)


def test_faults_round_trip_and_default_to_healthy():
    cfg = load_config(None, SPALL[0].format("outer_race").split() + [
        "bearings.right.faults.inner_waviness.orders:=[15, 17]",
        "bearings.right.faults.inner_waviness.amplitudes:=[1.0e-7, 2.0e-7]",
        "bearings.right.faults.inner_waviness.phases_deg:=[0.0, 90.0]", "faults.seed:=7"])
    assert cfg.with_parameters() == cfg
    assert cfg.bearings[0].faults.outer_race.depth == 2e-5
    assert cfg.bearings[0].faults.outer_race.position_deg == 270.0  # the load zone
    assert cfg.bearings[1].faults.inner_waviness.orders == (15, 17)
    assert not load_config().bearings[0].faults.any


# --- localized defects in the envelope spectrum ----------------------------------------------
def test_outer_race_spall_gives_bpfo_and_its_harmonics():
    """BPFO within 1 %, ≥ 10 dB above the median floor over 0-10 BPFO; 2×, 3× ≥ 6 dB; the
    band-passed kurtosis > 5."""
    sim, s = simulate([p.format("outer_race") for p in SPALL] + SLIP, 10.0)
    freqs = frequencies(sim)
    fs = sim.sample_rate
    for name in ("left_x", "left_y"):
        x = accelerometer(sim, s, name)
        f, S = averaged_envelope(x, fs)
        floor = np.median(S[(f > 0.0) & (f <= 10.0 * freqs.bpfo)])
        level, peak = line_db(f, S, freqs.bpfo, floor)
        assert abs(peak - freqs.bpfo) <= 0.01 * freqs.bpfo and level >= 10.0, (name, peak, level)
        for k in (2, 3):
            assert line_db(f, S, k * freqs.bpfo, floor)[0] >= 6.0, (name, k)
        assert indicators(band_pass(x, fs, BAND)).kurtosis > 5.0


def test_inner_race_spall_gives_bpfi_with_shaft_sidebands():
    """Under a 200 N radial force: BPFI and BPFI ± f_s ≥ 6 dB above their local floor."""
    sim, s = simulate([p.format("inner_race") for p in SPALL] + SLIP, 10.0,
                      wrench=(0.0, -200.0, 0.0, 0.0, 0.0))
    freqs = frequencies(sim)
    f, S = averaged_envelope(accelerometer(sim, s, "left_y"), sim.sample_rate)
    bands = fault_levels(f, S, freqs, tolerance=0.01).get("bpfi").bands
    carrier, lower, upper = bands[:3]
    assert abs(carrier.peak_hz - freqs.bpfi) <= 0.01 * freqs.bpfi
    assert min(carrier.level_db, lower.level_db, upper.level_db) >= 6.0, bands[:3]


def test_ball_spall_gives_twice_bsf_with_cage_sidebands():
    sim, s = simulate([p.format("ball") for p in SPALL] + SLIP, 10.0)
    freqs = frequencies(sim)
    f, S = averaged_envelope(accelerometer(sim, s, "left_y"), sim.sample_rate)
    bands = fault_levels(f, S, freqs, tolerance=0.01).get("bsf").bands
    carrier, lower, upper = bands[:3]
    assert abs(carrier.peak_hz - 2.0 * freqs.bsf) <= 0.01 * 2.0 * freqs.bsf
    assert min(carrier.level_db, lower.level_db, upper.level_db) >= 6.0, bands[:3]


def test_healthy_bearings_show_no_fault_band_and_gaussian_kurtosis():
    """20 seeds (slip and noise): a fault band ≥ 6 dB in at most one; kurtosis 3 ± 0.5."""
    hits = 0
    for seed in range(20):
        sim, s = simulate(SLIP + [f"faults.seed:={seed}"], 5.0)
        x = accelerometer(sim, s, "left_y")
        f, S = averaged_envelope(x, sim.sample_rate)
        levels = fault_levels(f, S, frequencies(sim))
        hits += max(v.level_db for v in levels.values()) >= 6.0
        assert abs(indicators(band_pass(x, sim.sample_rate, BAND)).kurtosis - 3.0) <= 0.5
    assert hits <= 1


def test_bpfo_line_converges_with_the_step():
    """The BPFO line of the envelope spectrum within 10 % of a run at 4× finer steps, at the
    default speed and at 10 000 rpm (the step resolves spall entry and exit and the
    resonance)."""
    for rpm in (1000.0, 10000.0):
        lines = []
        for steps in (2, 8):
            sim, s = simulate([p.format("outer_race") for p in SPALL] + SLIP + [
                f"simulation.steps_per_sample:={steps}"], 3.0, rpm=rpm)
            f, S = averaged_envelope(accelerometer(sim, s, "left_y"), sim.sample_rate)
            lines.append(line_db(f, S, frequencies(sim, rpm).bpfo, 1.0)[0])
        assert abs(lines[0] - lines[1]) <= 10.0 * math.log10(1.1), (rpm, lines)


def test_spall_in_the_load_zone_lowers_the_load_direction_stiffness_at_bpfo():
    """K^cg_22 (vertical) drops while a ball is over the spall: its BPFO line stands far above
    the healthy bearing's (whose balls are all preloaded, so its varying compliance barely
    reaches K22) and its minimum falls by more than 5 %."""
    def k22(overrides):
        cfg = load_config(None, list(overrides))
        sim = Simulator(cfg)
        fs = cfg.simulation.sample_rate
        sim.run(int(0.2 * fs))
        k = sim.run(int(2.0 * fs), matrices_every=8).stiffness[:, 1, 1]
        f = np.fft.rfftfreq(k.size, 8.0 / fs)
        amplitude = np.abs(np.fft.rfft((k - k.mean()) * np.hanning(k.size)))
        return k.min(), line_db(f, amplitude ** 2, frequencies(sim).bpfo, 1.0)[0]

    healthy_min, healthy_line = k22([])
    spall_min, spall_line = k22([p.format("outer_race") for p in SPALL])
    assert spall_line - healthy_line >= 40.0  # dB of K22's power at BPFO
    assert spall_min < 0.95 * healthy_min


# --- waviness and ball diameters (Wardle's rules) ----------------------------------------------
def strongest_line(overrides, component, seconds=2.0):
    """The frequency (Hz) and amplitude of the strongest spectral line of the left bearing's
    load component (0 x radial, 2 z axial) without gravity and unbalance (the healthy bearing
    then has none), and the simulator."""
    cfg = load_config(None, ["rotor.gravity:=[0.0, 0.0, 0.0]", "rotor.eccentricity_a:=0.0",
                             "rotor.eccentricity_b:=0.0"] + list(overrides))
    sim = Simulator(cfg)
    fs = cfg.simulation.sample_rate
    sim.run(int(0.2 * fs))
    x = sim.run(int(seconds * fs)).bearing_loads[:, 0, component]
    amplitude = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size)))
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    i = int(np.argmax(amplitude))
    return f[i], amplitude[i], amplitude, f, sim


def waviness(race, order):
    key = f"bearings.left.faults.{race}_waviness"
    return [f"{key}.orders:=[{order}]", f"{key}.amplitudes:=[1.0e-7]", f"{key}.phases_deg:=[30.0]"]


@pytest.mark.parametrize("race, order, radial", [
    ("outer", 15, True), ("outer", 17, True), ("outer", 16, False),
    ("inner", 15, True), ("inner", 17, True), ("inner", 16, False)])
def test_waviness_follows_wardles_rules(race, order, radial):
    """Nb = 16 balls. Outer race: order Nb ± 1 → radial vibration at Nb f_c, order Nb → axial
    at Nb f_c. Inner race: order Nb ∓ 1 → radial at Nb (f_s − f_c) ∓ f_s, order Nb → axial at
    Nb (f_s − f_c). The other direction stays (nearly) silent at that frequency."""
    _, _, _, _, sim = strongest_line([], 0, 0.01)
    fr = sim.rotor.bearings[0].operating_frequencies(1000.0)
    expected = fr.bpfo if race == "outer" else fr.bpfi + (order - 16) * fr.shaft
    peak, level, _, _, _ = strongest_line(waviness(race, order), 0 if radial else 2)
    assert abs(peak - expected) <= 0.01 * expected, (peak, expected)
    _, _, other, f, _ = strongest_line(waviness(race, order), 2 if radial else 0)
    assert other[np.argmin(np.abs(f - peak))] < 0.01 * level


def test_ball_diameter_deviations_give_lines_at_multiples_of_the_cage_frequency():
    """Every line of the radial load (≥ 5 % of the strongest) is a multiple k f_c: within half
    a bin plus 0.1 % (f_c at α_p here, the simulated cage turns at the free angle's rate, 0.05 %
    slower)."""
    peak, level, amplitude, f, sim = strongest_line(
        ["bearings.left.faults.ball_diameter_std:=1.0e-6"], 0)
    f_c = sim.rotor.bearings[0].operating_frequencies(1000.0).cage
    lines = signal.find_peaks(amplitude, height=0.05 * level)[0]
    assert lines.size >= 2
    for i in lines:
        k = round(f[i] / f_c)
        assert k >= 1 and abs(f[i] - k * f_c) <= 0.25 + 1e-3 * f[i], (f[i], f_c)


# --- spall geometry ------------------------------------------------------------------------------
def spall_depth_at(arc, time=0.0, **spall):
    """−o_j of a ball ``arc`` m along the outer race from the centre of an outer-race spall,
    and the bearing."""
    base = load_config().bearings[0]
    bearing = Bearing(replace(base, faults=BearingFaults(outer_race=RaceSpall(**spall))))
    r_o = 0.5 * (base.pitch_diameter + base.ball_diameter
                 * math.cos(bearing.preload_contact_angle))
    psi = math.radians(spall["position_deg"]) + arc / r_o  # ball 1 at the cage angle
    return -bearing.offsets(psi, 0.0, time)[0, 0], base


def test_spall_depth_is_limited_by_the_ball_and_follows_its_profile():
    """λ_max = min(depth, D_b/2 − √(D_b²/4 − w²/4)); half-sine λ = λ_max sin(π s/w)."""
    w = 2e-3
    deep, base = spall_depth_at(0.0, width=w, depth=1e-3, position_deg=250.0)
    db = base.ball_diameter
    assert deep == pytest.approx(db / 2 - math.sqrt(db * db / 4 - w * w / 4), rel=1e-12)
    shallow, _ = spall_depth_at(0.3 * w, width=w, depth=5e-6, position_deg=250.0,
                                profile="half_sine")
    assert shallow == pytest.approx(5e-6 * math.sin(math.pi * 0.8), rel=1e-9)  # s = 0.8 w
    assert spall_depth_at(0.51 * w, width=w, depth=5e-6, position_deg=250.0)[0] == 0.0


def test_spall_width_grows_at_its_rate_up_to_its_limit():
    spall = {"width": 1e-3, "depth": 5e-6, "position_deg": 270.0, "growth_rate": 5e-4}
    assert spall_depth_at(0.6e-3, 0.0, **spall)[0] == 0.0  # outside w/2 = 0.5 mm
    assert spall_depth_at(0.6e-3, 1.0, **spall)[0] == 5e-6  # w = 1.5 mm after 1 s
    assert spall_depth_at(0.6e-3, 1.0, max_width=1.1e-3, **spall)[0] == 0.0


def test_faults_set_while_running_take_effect_at_the_next_sample():
    cfg = load_config()
    running, healthy = Simulator(cfg), Simulator(cfg)
    for sim in (running, healthy):
        sim.run(2560)
    faulty = load_config(None, [p.format("outer_race") for p in SPALL])
    running.set_faults(faulty)
    a, b = running.run(2560), healthy.run(2560)
    np.testing.assert_array_equal(a.q[0], b.q[0])  # the state runs on
    assert a.t[0] == b.t[0]
    assert np.max(np.abs(a.bearing_loads[:, 0, 1] - b.bearing_loads[:, 0, 1])) > 1.0  # N
    running.set_faults(faulty.with_parameters(speed_rpm=2000.0))  # only the faults are taken
    assert running.speed_rpm == cfg.speed_rpm
    with pytest.raises(ValueError):
        running.set_faults(faulty.with_parameters(**{"bearings.left.preload": 70.0}))
