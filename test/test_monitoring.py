"""rotor_bearing_sim.monitoring on synthetic signals with known answers: indicators of noise and
of a sine (closed forms), the Fast Kurtogram's band and the squared envelope spectrum's peak for
an impulse train ringing a resonance, fault levels on a constructed spectrum, detection of
simulated outer- and inner-race faults, and false alarms on healthy signals."""
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy import stats

from rotor_bearing_sim.frequencies import CharacteristicFrequencies
from rotor_bearing_sim.monitoring import (
    Settings,
    Thresholds,
    analyse,
    assess,
    envelope_spectrum,
    fast_kurtogram,
    fault_levels,
    indicators,
)

FS = 20000.0  # Hz
# SKF 6205 (CWRU's drive-end bearing): 9 balls, D_b 7.94 mm, d_m 39.04 mm, contact angle 0
GEOMETRY = dict(balls=9, ball_diameter=7.94e-3, pitch_diameter=39.04e-3)


def ringing(times, fs, n, resonance, damping, amplitudes=1.0):
    """Sum of decaying sinusoids (resonance Hz, damping ratio) starting at ``times`` (s)."""
    x = np.zeros(n)
    t = np.arange(n) / fs
    wd = 2 * math.pi * resonance
    amps = np.broadcast_to(amplitudes, np.shape(times))
    length = int(8.0 / (damping * wd) * fs)
    for t0, a in zip(times, amps):
        i = int(math.ceil(t0 * fs))
        tau = t[i:i + length] - t0
        x[i:i + length] += a * np.exp(-damping * wd * tau) * np.sin(wd * tau)
    return x


@pytest.mark.slow
def test_the_library_imports_neither_ros_nor_the_model():
    code = ("import sys, rotor_bearing_sim.monitoring; "
            "print(sorted(m for m in ('rclpy', 'numba', 'rotor_bearing_sim.model') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_indicators_of_a_sine():
    """A sine of amplitude A: RMS A/√2, peak A, crest √2, kurtosis 3/2 (mean sin⁴ / (mean sin²)²
    = (3/8)/(1/4))."""
    a = 2.5
    x = a * np.cos(2 * math.pi * 10.0 * np.arange(10000) / 1000.0)  # 100 whole periods
    ind = indicators(x)
    assert ind.rms == pytest.approx(a / math.sqrt(2), rel=1e-9)
    assert ind.peak == pytest.approx(a, rel=1e-12)
    assert ind.crest == pytest.approx(math.sqrt(2), rel=1e-9)
    assert ind.kurtosis == pytest.approx(1.5, rel=1e-9)


def test_indicators_of_gaussian_noise():
    """Gaussian noise of σ = 3: RMS σ, kurtosis 3 (standard error √(24/N) = 0.015), crest factor
    near the median of max |x|/σ over N samples, c with 2 Q(c) N = ln 2."""
    n = 100_000
    x = np.random.default_rng(1).normal(0.0, 3.0, n)
    ind = indicators(x)
    assert ind.rms == pytest.approx(3.0, rel=0.01)
    assert ind.kurtosis == pytest.approx(3.0, abs=0.08)
    assert ind.crest == pytest.approx(stats.norm.isf(math.log(2) / (2 * n)), rel=0.15)


def test_indicators_reject_bad_input():
    with pytest.raises(ValueError, match="1-D"):
        indicators(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="NaN"):
        indicators([1.0, math.nan, 2.0])


def impulse_train(rate, resonance, seed, seconds=2.0, noise=0.3, jitter=0.0):
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    period = 1.0 / rate
    times = np.arange(0.01, seconds - 0.01, period)
    times = times + rng.normal(0.0, jitter * period, times.size)
    return ringing(times, FS, n, resonance, 0.03) + rng.normal(0.0, noise, n)


@pytest.mark.parametrize("resonance", [2300.0, 6100.0])
def test_kurtogram_band_holds_the_resonance(resonance):
    """Impulses at 87 Hz ringing a resonance (ζ = 0.03) in Gaussian noise: the band of largest
    spectral kurtosis contains the resonance."""
    kg = fast_kurtogram(impulse_train(87.0, resonance, seed=2), FS, nlevel=6)
    lo, hi = kg.band_hz
    assert lo <= resonance <= hi
    assert kg.kurtosis.shape == (12, 3 * 2**6)
    assert kg.levels[0] == 0.0 and kg.levels[2] == pytest.approx(math.log2(3))
    assert kg.max_kurtosis == pytest.approx(kg.kurtosis.max())


def test_kurtogram_of_intermittent_noise():
    """White Gaussian noise switched on a fraction p = 1/4 of the time: every band holds the
    same intermittent Gaussian process, whose spectral kurtosis is E|c|⁴/E²|c|² − 2 = 2/p − 2
    = 6 for a complex envelope (Antoni 2006), and the real signal's kurtosis 3/p − 3 = 9."""
    n = 2**17
    gate = (np.arange(n) % 16384) < 4096
    kg = fast_kurtogram(np.random.default_rng(7).normal(size=n) * gate, 1.0, nlevel=6)
    assert kg.kurtosis[0, 0] == pytest.approx(9.0, abs=0.5)
    for row in kg.kurtosis[1:]:
        assert np.median(row) == pytest.approx(6.0, abs=0.75)
        assert np.all(np.abs(row - 6.0) < 1.5)


def test_kurtogram_of_gaussian_noise_is_near_zero():
    """Spectral kurtosis of Gaussian noise is 0 in every band (sampling spread only)."""
    kg = fast_kurtogram(np.random.default_rng(3).normal(size=40000), FS, nlevel=5)
    assert kg.kurtosis.max() < 0.3


def test_kurtogram_respects_the_band_limits():
    kg = fast_kurtogram(impulse_train(87.0, 2300.0, seed=2), FS, nlevel=6,
                        min_bandwidth_hz=1000.0, min_frequency_hz=2500.0)
    assert kg.bandwidth_hz >= 1000.0 and kg.band_hz[0] >= 2500.0
    with pytest.raises(ValueError, match="nlevel"):
        fast_kurtogram(np.zeros(1000), FS, nlevel=6)


@pytest.mark.parametrize("prewhiten", [False, True])
def test_envelope_peak_at_the_impulse_rate(prewhiten):
    """The squared envelope spectrum of the impulse train (band from the kurtogram) peaks at
    the impulse rate within one bin (FS/N), above 20 Hz. The impacts jitter by 1 % of the
    period, as a bearing's do (slip): pre-whitening would reduce a strictly periodic train to
    a comb of unit lines. Without pre-whitening the band holds the resonance (pre-whitening
    flattens it, so the band may lie beside it)."""
    rate = 87.0
    x = impulse_train(rate, 4200.0, seed=4, jitter=0.01)
    x += 0.5 * np.sin(2 * math.pi * 31.0 * np.arange(x.size) / FS)  # a shaft line
    f, s, band = envelope_spectrum(x, FS, prewhiten=prewhiten)
    assert prewhiten or band[0] <= 4200.0 <= band[1]
    above = f > 20.0
    peak = f[above][np.argmax(s[above])]
    assert abs(peak - rate) <= f[1] - f[0]


def test_envelope_of_a_given_band_and_bad_band():
    x = impulse_train(87.0, 4200.0, seed=4)
    f, s, band = envelope_spectrum(x, FS, band=(3500.0, 5000.0))
    assert band == (3500.0, 5000.0)
    assert f.shape == s.shape == (x.size // 2 + 1,)
    with pytest.raises(ValueError, match="band"):
        envelope_spectrum(x, FS, band=(5000.0, 3500.0))


def test_fault_frequencies_from_geometry_match_cwru_multiples():
    """The kinematic formulas for CWRU's SKF 6205 against CWRU's published multiples of f_s."""
    fr = CharacteristicFrequencies.from_geometry(30.0, **GEOMETRY)
    assert fr.bpfo / 30.0 == pytest.approx(3.5848, rel=2e-3)
    assert fr.bpfi / 30.0 == pytest.approx(5.4152, rel=2e-3)
    assert fr.f_c / 30.0 == pytest.approx(0.39828, rel=2e-3)
    assert fr.bsf / 30.0 == pytest.approx(2.357, rel=2e-3)
    with pytest.raises(ValueError, match="bpfo"):
        CharacteristicFrequencies(30.0, 12.0, -1.0, 160.0, 70.0)


def test_fault_levels_on_a_constructed_spectrum():
    """A flat floor of 1 with a line of 100 at BPFO × 1.015 (slip inside the 2 % tolerance) and
    of 1000 at BPFI − f_s: BPFO reads 20 dB at the line, BPFI's first band (its carrier) reads
    0 dB but its lower sideband 30 dB; a line outside the tolerance is not seen."""
    fr = CharacteristicFrequencies(30.0, 12.0, 108.0, 162.0, 70.0)
    f = np.arange(0.0, 1000.0, 0.1)
    s = np.ones_like(f)
    s[np.argmin(np.abs(f - 108.0 * 1.015))] = 100.0
    s[np.argmin(np.abs(f - 132.0))] = 1000.0
    s[np.argmin(np.abs(f - 2 * 70.0 * 1.03))] = 1000.0  # 3 % off 2×BSF
    lv = fault_levels(f, s, fr, tolerance=0.02)
    assert lv["bpfo"].level_db == pytest.approx(20.0)
    assert lv["bpfo"].peak_hz == pytest.approx(109.6, abs=0.051)
    assert lv["bpfi"].level_db == pytest.approx(0.0)
    assert [b.centre_hz for b in lv["bpfi"].bands[:3]] == [162.0, 132.0, 192.0]
    assert lv["bpfi"].bands[1].level_db == pytest.approx(30.0)
    assert lv["bsf"].level_db == pytest.approx(0.0)
    assert len(lv["ftf"].bands) == 3
    short = fault_levels(f[f < 164.0], s[f < 164.0], fr)  # BPFI 162 × 1.02 beyond the range
    assert short["bpfi"].level_db == 0.0 and math.isnan(short["bpfi"].peak_hz)
    assert [b.centre_hz for b in short["bpfi"].bands] == [132.0]


def test_assess_names_the_strongest_fault():
    fr = CharacteristicFrequencies(30.0, 12.0, 114.4, 162.0, 70.0)
    f = np.arange(0.0, 1000.0, 0.1)
    s = np.ones_like(f)
    s[np.argmin(np.abs(f - 114.4))] = 50.0  # +17 dB
    result = assess(fault_levels(f, s, fr))
    assert (result.status, result.fault) == ("WARN", "bpfo")
    assert result.reason == "outer race (BPFO 114.4 Hz) +17 dB"
    assert assess(fault_levels(f, s, fr), Thresholds(10.0, 15.0)).status == "ERROR"
    assert assess(fault_levels(f, np.ones_like(f), fr)).status == "OK"
    with pytest.raises(ValueError, match="warn_db"):
        Thresholds(20.0, 10.0)


def machine(seed, f_s, fault=None, seconds=2.0, slip=0.015):
    """Housing acceleration: shaft harmonics, a resonance at 3.7 kHz rung by random small
    impulses (Poisson, 40/s), Gaussian noise; ``fault`` 'bpfo', 'bpfi' or 'bsf' adds impacts
    at BPFO, BPFI or 2×BSF slowed by a random slip of up to ``slip``, with 1 % jitter, those of
    BPFI modulated at f_s (the spall turns through the load zone) and of 2×BSF at f_c (the
    ball does, with the cage)."""
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    t = np.arange(n) / FS
    x = sum(rng.uniform(0.2, 1.0) / k * np.sin(2 * math.pi * k * f_s * t + rng.uniform(0, 6.3))
            for k in range(1, 6))
    random_times = np.sort(rng.uniform(0.0, seconds - 0.01, rng.poisson(40 * seconds)))
    x += ringing(random_times, FS, n, 3700.0, 0.03, rng.exponential(0.3, random_times.size))
    x += rng.normal(0.0, 0.3, n)
    if fault is not None:
        rate, modulation = fault_rate(CharacteristicFrequencies.from_geometry(f_s, **GEOMETRY),
                                      fault)
        times = np.arange(0.005, seconds - 0.01, 1.0 / (rate * (1.0 - rng.uniform(0.0, slip))))
        times += rng.normal(0.0, 0.01 / rate, times.size)
        x += ringing(times, FS, n, 3700.0, 0.03,
                     1.2 * (0.6 + 0.4 * np.cos(2 * math.pi * modulation * times)))
    return x


def fault_rate(fr, fault):
    """A fault's impact rate and the frequency modulating its impacts (Hz)."""
    return {"bpfo": (fr.bpfo, 0.0), "bpfi": (fr.bpfi, fr.f_s), "bsf": (2 * fr.bsf, fr.f_c)}[fault]


@pytest.mark.parametrize("fault", ["bpfo", "bpfi", "bsf"])
def test_simulated_faults_are_found(fault):
    """A fault's impacts (with slip) over the healthy machine: the status names it, at its
    frequency (BPFO, BPFI, 2×BSF) within the 2 % tolerance, above the ERROR threshold; the
    band holds the resonance and the band-passed signal is more impulsive than the raw one."""
    f_s = 29.5
    fr = CharacteristicFrequencies.from_geometry(f_s, **GEOMETRY)
    result = analyse(machine(5, f_s, fault), FS, fr)
    assert result.assessment.status == "ERROR"
    assert result.assessment.fault == fault
    assert result.assessment.frequency_hz == pytest.approx(fault_rate(fr, fault)[0], rel=0.02)
    assert result.band_hz[0] <= 3700.0 <= result.band_hz[1]
    assert result.band_passed.kurtosis > result.raw.kurtosis


def test_healthy_machines_raise_at_most_one_warning():
    """Healthy machines (shaft harmonics, random small impulses, noise) at speeds slipping by up
    to 2 % from the nominal one, 20 seeds: at most one WARN with the default thresholds."""
    nominal = 29.5
    fr = CharacteristicFrequencies.from_geometry(nominal, **GEOMETRY)
    rng = np.random.default_rng(6)
    statuses = [analyse(machine(seed, nominal * (1 + rng.uniform(-0.02, 0.02))), FS, fr,
                        Settings()).assessment.status for seed in range(20)]
    assert statuses.count("ERROR") == 0
    assert statuses.count("WARN") <= 1
