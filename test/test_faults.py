"""Bearing faults against theory: the characteristic frequencies of the squared envelope
spectrum of the faulty bearing's housing accelerometer (Randall & Antoni, MSSP 25 (2011)
485-520), Wardle's waviness rules (Proc IMechE 202 (1988) 305-312), and today's results for a
healthy bearing (a run of the model before the faults existed, test/data).

The spindle is the default (grinding spindle of Table 6) at 1000 rpm with gravity, cage slip 1 %
on both bearings and accelerometer noise; a spall 1 mm wide, 20 µm deep, on the left bearing
(the runs: ``rotor_bearing_sim.reproduction.fault_runs``, shared with the report's fault
section).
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
    DEFAULT_CAGE_SLIP,
    SPALL_PARTS,
    BearingFaults,
    ConfigError,
    RaceSpall,
    load_config,
)
from rotor_bearing_sim.model import Bearing, kernel
from rotor_bearing_sim.model.dynamics import Simulator
from rotor_bearing_sim.monitoring import band_pass, envelope_spectrum, fault_levels, indicators
from rotor_bearing_sim.reproduction import fault_runs as runs
from rotor_bearing_sim.reproduction.fault_runs import accelerometer, line_db
from rotor_bearing_sim.reproduction.fault_runs import fault_frequencies as frequencies
from rotor_bearing_sim.reproduction.fault_runs import record as simulate

sys.path.insert(0, str(Path(__file__).parent))
from healthy_reference import FIXTURE, reference_run  # noqa: E402

BAND = (2500.0, 5500.0)  # Hz, around the default housing resonance
SLIP = runs.cage_slip()  # 1 % on both bearings


def averaged_envelope(x, fs, segment=1.0):
    """(f, S): the squared envelope spectra of consecutive segments, averaged."""
    n = int(segment * fs)
    spectra = [envelope_spectrum(x[i:i + n], fs, band=BAND) for i in range(0, x.size - n + 1, n)]
    return spectra[0].f, np.mean([s.S for s in spectra], axis=0)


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


def test_faults_round_trip_and_default_to_healthy_bearings_with_cage_slip():
    cfg = load_config(None, runs.spall("outer_race")[:1] + [
        "bearings.right.faults.inner_waviness.orders:=[15, 17]",
        "bearings.right.faults.inner_waviness.amplitudes:=[1.0e-7, 2.0e-7]",
        "bearings.right.faults.inner_waviness.phases_deg:=[0.0, 90.0]", "faults.seed:=7"])
    assert cfg.with_parameters() == cfg
    assert cfg.bearings[0].faults.outer_race.depth == 2e-5
    assert cfg.bearings[0].faults.outer_race.position_deg == 270.0  # the load zone
    assert cfg.bearings[1].faults.inner_waviness.orders == (15, 17)
    assert load_config().bearings[0].faults == BearingFaults(cage_slip=DEFAULT_CAGE_SLIP)


# --- localized defects in the envelope spectrum ----------------------------------------------
def test_outer_race_spall_gives_bpfo_and_its_harmonics():
    """BPFO within 1 %, ≥ 10 dB above the median floor over 0-10 BPFO; 2×, 3× ≥ 6 dB; the
    band-passed kurtosis > 5."""
    sim, s = simulate(runs.spall("outer_race") + SLIP, 10.0)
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
    """Under a radial force that makes a load zone (runs.CUTTING_FORCE): BPFI and its load-zone
    sidebands BPFI ± f_s ≥ 6 dB above their local floor."""
    sim, s = simulate(runs.spall("inner_race") + SLIP, 10.0, wrench=runs.CUTTING_FORCE)
    freqs = frequencies(sim)
    f, S = averaged_envelope(accelerometer(sim, s, "left_y"), sim.sample_rate)
    bands = fault_levels(f, S, freqs, tolerance=0.01).get("bpfi").bands
    carrier, lower, upper = bands[:3]
    assert abs(carrier.peak_hz - freqs.bpfi) <= 0.01 * freqs.bpfi
    assert min(carrier.level_db, lower.level_db, upper.level_db) >= 6.0, bands[:3]


def test_ball_spall_gives_twice_bsf_with_cage_sidebands():
    sim, s = simulate(runs.spall("ball") + SLIP, 10.0)
    freqs = frequencies(sim)
    f, S = averaged_envelope(accelerometer(sim, s, "left_y"), sim.sample_rate)
    bands = fault_levels(f, S, freqs, tolerance=0.01).get("bsf").bands
    carrier, lower, upper = bands[:3]
    assert abs(carrier.peak_hz - 2.0 * freqs.bsf) <= 0.01 * 2.0 * freqs.bsf
    assert min(carrier.level_db, lower.level_db, upper.level_db) >= 6.0, bands[:3]


@pytest.mark.slow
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


@pytest.mark.slow
def test_bpfo_line_converges_with_the_step():
    """The BPFO line of the envelope spectrum within 10 % of a run at 4× finer steps, at the
    default speed and at 10 000 rpm (the step resolves spall entry and exit and the
    resonance)."""
    for rpm in (1000.0, 10000.0):
        lines = []
        for steps in (2, 8):
            sim, s = simulate(runs.spall("outer_race") + SLIP + [
                f"simulation.steps_per_sample:={steps}"], 3.0, rpm=rpm)
            f, S = averaged_envelope(accelerometer(sim, s, "left_y"), sim.sample_rate)
            lines.append(line_db(f, S, frequencies(sim, rpm).bpfo, 1.0)[0])
        assert abs(lines[0] - lines[1]) <= 10.0 * math.log10(1.1), (rpm, lines)


def test_spall_in_the_load_zone_lowers_the_load_direction_stiffness_at_bpfo():
    """K^cg_22 (vertical) drops while a ball is over the spall: its BPFO line stands far above
    the healthy bearing's (whose balls are all preloaded, so its varying compliance barely
    reaches K22) and its minimum falls by more than 5 %."""
    healthy, spall = runs.k22_line([]), runs.k22_line(runs.spall("outer_race"))
    assert spall.bpfo_db - healthy.bpfo_db >= 40.0  # dB of K22's power at BPFO
    assert spall.minimum < 0.95 * healthy.minimum


# --- waviness and ball diameters (Wardle's rules) ----------------------------------------------
@pytest.mark.parametrize("race, order, radial", [
    ("outer", 15, True), ("outer", 17, True), ("outer", 16, False),
    ("inner", 15, True), ("inner", 17, True), ("inner", 16, False)])
def test_waviness_follows_wardles_rules(race, order, radial):
    """Nb = 16 balls. Outer race: order Nb ± 1 → radial vibration at Nb f_c, order Nb → axial
    at Nb f_c. Inner race: order Nb ∓ 1 → radial at Nb (f_s − f_c) ∓ f_s, order Nb → axial at
    Nb (f_s − f_c). The other direction stays (nearly) silent at that frequency."""
    spectra = runs.load_spectra(runs.waviness(race, order))  # without gravity and unbalance
    fr = spectra.simulator.rotor.bearings[0].operating_frequencies(1000.0)
    expected = fr.bpfo if race == "outer" else fr.bpfi + (order - 16) * fr.f_s
    peak, level = spectra.strongest(0 if radial else 2)
    assert abs(peak - expected) <= 0.01 * expected, (peak, expected)
    assert spectra.at(2 if radial else 0, peak) < 0.01 * level


def test_ball_diameter_deviations_give_lines_at_multiples_of_the_cage_frequency():
    """Every line of the radial load (≥ 5 % of the strongest) is a multiple k f_c, the strongest
    f_c itself (the ball set's deviations turn with the cage): within half a bin plus 0.1 % (f_c
    at α_p here, the simulated cage turns at the free angle's rate, 0.05 % slower)."""
    spectra = runs.load_spectra(["bearings.left.faults.ball_diameter_std:=1.0e-6"])
    f, amplitude, (_, level) = spectra.f, spectra.amplitudes[:, 0], spectra.strongest(0)
    f_c = spectra.simulator.rotor.bearings[0].operating_frequencies(1000.0).f_c
    lines = signal.find_peaks(amplitude, height=0.05 * level)[0]
    assert lines.size >= 1 and round(f[lines[np.argmax(amplitude[lines])]] / f_c) == 1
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


def test_the_spall_parts_are_the_kernels_rows():
    assert [SPALL_PARTS[k] for k in (kernel.PART_OUTER_RACE, kernel.PART_INNER_RACE,
                                     kernel.PART_BALL)] == ["outer_race", "inner_race", "ball"]


def test_spall_width_grows_at_its_rate_up_to_its_limit():
    spall = {"width": 1e-3, "depth": 5e-6, "position_deg": 270.0, "growth_rate": 5e-4}
    assert spall_depth_at(0.6e-3, 0.0, **spall)[0] == 0.0  # outside w/2 = 0.5 mm
    assert spall_depth_at(0.6e-3, 1.0, **spall)[0] == 5e-6  # w = 1.5 mm after 1 s
    assert spall_depth_at(0.6e-3, 1.0, max_width=1.1e-3, **spall)[0] == 0.0


# --- the same physics whichever way a fault arrives -------------------------------------------
EVERY_FAULT_KIND = {
    "outer race spall": runs.spall("outer_race") + [
        "bearings.left.faults.outer_race.position_deg:=0.0"],  # under ball 1 at ψc = 0
    "inner race spall": runs.spall("inner_race"),
    "ball spall": runs.spall("ball"),
    "half-sine growing spall": runs.spall("outer_race", width=5e-4) + [
        "bearings.left.faults.outer_race.profile:=half_sine",
        "bearings.left.faults.outer_race.growth_rate:=0.02",
        "bearings.left.faults.outer_race.max_width:=1.5e-3"],
    "outer waviness": runs.waviness("outer", 17),
    "inner waviness": runs.waviness("inner", 15),
    "ball diameter deviations": ["bearings.right.faults.ball_diameter_deviations:="
                                 f"{[2e-6 * math.cos(j) for j in range(16)]}"],
    "drawn ball diameters": ["bearings.left.faults.ball_diameter_std:=1e-6"],
    "cage slip": SLIP,
    "all at once": runs.spall("outer_race") + runs.spall("inner_race", "right")
    + runs.waviness("inner", 15) + ["bearings.right.faults.ball_diameter_std:=1e-6"] + SLIP,
}


@pytest.mark.parametrize("kind", EVERY_FAULT_KIND)
def test_the_preload_reaction_is_the_healthy_bearings(kind):
    """F^b(0) = (0, 0, preload, 0, 0) of each bearing whatever its faults (docs/conventions.md: the
    preload reaction is balanced inside the bearing arrangement): the axial preload on the
    outer ring, no radial force or moment."""
    for b in load_config(None, EVERY_FAULT_KIND[kind]).bearings:
        np.testing.assert_allclose(Bearing(b).preload_load(), [0.0, 0.0, b.preload, 0.0, 0.0],
                                   rtol=0.0, atol=1e-9 * b.preload)


@pytest.mark.parametrize("kind", EVERY_FAULT_KIND)
def test_a_fault_from_the_start_is_the_fault_set_at_the_start(kind):
    """Simulator(faulty) and Simulator(healthy).set_faults(faulty) are one run: the same state,
    bearing loads and accelerometer readings over 20 ms at 1000 rpm, and the same matrices."""
    faulty = load_config(None, EVERY_FAULT_KIND[kind])
    started = Simulator(faulty)
    given = Simulator(load_config())
    given.set_faults(faulty)
    np.testing.assert_array_equal(started.state, given.state)
    np.testing.assert_array_equal(started.housing_state, given.housing_state)
    a, b = started.run(512, matrices_every=64), given.run(512, matrices_every=64)
    for key in ("q", "qd", "bearing_loads", "accelerometers", "stiffness", "damping"):
        x, y = getattr(a, key), getattr(b, key)
        np.testing.assert_allclose(x, y, rtol=0.0, atol=1e-13 * np.max(np.abs(x)), err_msg=key)
    np.testing.assert_array_equal(started.equilibrium, given.equilibrium)


def test_faults_set_while_running_take_effect_at_the_next_sample():
    cfg = load_config()
    running, healthy = Simulator(cfg), Simulator(cfg)
    for sim in (running, healthy):
        sim.run(2560)
    faulty = load_config(None, runs.spall("outer_race"))
    running.set_faults(faulty)
    a, b = running.run(2560), healthy.run(2560)
    np.testing.assert_array_equal(a.q[0], b.q[0])  # the state runs on
    assert a.t[0] == b.t[0]
    assert np.max(np.abs(a.bearing_loads[:, 0, 1] - b.bearing_loads[:, 0, 1])) > 1.0  # N
    running.set_faults(faulty.with_parameters(speed_rpm=2000.0))  # only the faults are taken
    assert running.speed_rpm == cfg.speed_rpm
    with pytest.raises(ValueError):
        running.set_faults(faulty.with_parameters(**{"bearings.left.preload": 70.0}))


def test_a_growing_spall_set_while_running_grows_from_then():
    """w(t) = width + rate (t − t_set) for the bearing whose faults were set at t_set; a
    bearing whose faults did not change keeps growing from its own start."""
    growing = ["bearings.right.faults.outer_race.depth:=2e-5",
               "bearings.right.faults.outer_race.growth_rate:=1e-3"]
    sim = Simulator(load_config(None, growing), accelerometers=())
    sim.run(2560)
    t_set = sim.time
    later = load_config(None, growing + runs.spall("outer_race") + [
        "bearings.left.faults.outer_race.width:=5e-4",
        "bearings.left.faults.outer_race.growth_rate:=2e-3"])
    sim.set_faults(later)

    assert sim.spall_widths("left")["outer_race"] == pytest.approx(5e-4)
    assert sim.spall_widths("right")["outer_race"] == pytest.approx(1e-3 + 1e-3 * t_set)
    sim.run(2560)
    assert sim.time == pytest.approx(t_set + 0.1)
    assert sim.spall_widths("left")["outer_race"] == pytest.approx(5e-4 + 2e-4)
    assert sim.spall_widths("right")["outer_race"] == pytest.approx(1e-3 + 1e-3 * sim.time)
    assert sim.rotor.faults.spalls[0, kernel.PART_OUTER_RACE, kernel.SP_START] == t_set
