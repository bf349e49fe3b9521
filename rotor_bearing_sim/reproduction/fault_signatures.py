"""The report's fault section: what a condition monitor sees on the defective bearing's housing
accelerometer, against the theory's fault frequencies (Randall & Antoni, MSSP 25 (2011)
485-520), Wardle's waviness rules (Proc IMechE 202 (1988) 305-312) and the stiffness drop over
a spall. One item, :func:`faults`, returning a frozen :class:`FaultsResult`; nothing draws.

Each envelope case is analysed as ``rotor_bearing_sim.monitoring.analyse`` does it with its
default ``Settings``: cepstral pre-whitening, the demodulation band of the Fast Kurtogram
(above and at least as wide as the highest fault band), the squared envelope spectrum of the
whole record, each fault band's level over its local median floor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from ..frequencies import CharacteristicFrequencies
from ..monitoring import FAULTS, Analysis, Settings, analyse
from . import fault_runs as runs
from .checks import Check, held
from .text import fmt_pct, pct

Progress = Callable[[str], None]

#: the envelope cases in report order: kind → title
KINDS = {"healthy": "healthy", "outer_race": "outer-race spall",
         "inner_race": "inner-race spall", "ball": "ball spall"}
#: the fault each case shows (key of monitoring.FAULTS)
EXPECTED = {"healthy": None, "outer_race": "bpfo", "inner_race": "bpfi", "ball": "bsf"}
SENSOR = "left_y"  # the defective bearing's accelerometer along the load (gravity) direction
RECORD = 10.0  # s per case
HEALTHY_SEEDS = 20
FLOOR_SPAN = 10.0  # the outer-race floor: median of the spectrum over 0 … 10 BPFO
PEAK_TOLERANCE = 0.01  # a fault line's peak within 1 % of theory
LINE_DB = 10.0  # BPFO above the median floor
BAND_DB = 6.0  # harmonics and sidebands above their floor
KURTOSIS_FAULT = 5.0  # band-passed kurtosis of an impulsive (faulty) signal exceeds this
KURTOSIS_HEALTHY = (2.5, 3.5)  # Gaussian: 3 ± 0.5
K22_RATIO_DB = 40.0  # K22's BPFO line, spall over healthy, "well above"
K22_DROP = 0.95  # the spall's K22 minimum below this fraction of the healthy one's


def _quiet(_text: str) -> None:
    pass


def _hz(value: float) -> str:
    return f"{value:.2f} Hz"


@dataclass(frozen=True)
class EnvelopeCase:
    """One run of :data:`KINDS`: ``kind``, ``conditions`` (text), the ``sensor`` analysed,
    ``frequencies`` (theory at α_p), the monitor's ``analysis`` (band, squared envelope
    spectrum, fault levels, indicators, status), ``plain`` (the same without cepstral
    pre-whitening), ``floor`` (median of the spectrum over 0 … 10 BPFO, u⁴), ``statements``
    and the summary ``check``."""

    kind: str
    conditions: str
    sensor: str
    frequencies: CharacteristicFrequencies
    analysis: Analysis
    plain: Analysis
    floor: float
    statements: tuple[Check, ...]
    check: Check

    @property
    def title(self) -> str:
        return KINDS[self.kind]

    @property
    def kurtosis(self) -> float:
        """Kurtosis of the band-passed signal."""
        return self.analysis.band_passed.kurtosis


def band_names(key: str, harmonics: int = 3) -> list[str]:
    """Names of the bands of fault ``key`` in the order of monitoring.fault_bands (harmonic
    by harmonic, carrier before sidebands): 'BPFO', '2×BPFO', 'BPFI − f_s', '2×BSF + f_c'."""
    names = []
    for k in range(1, harmonics + 1):
        n = "" if k == 1 else f"{k}×"
        if key == "bpfo":
            names.append(f"{n}BPFO")
        elif key == "ftf":
            names.append(f"{n}FTF")
        else:
            carrier, side = (f"{n}BPFI", "f_s") if key == "bpfi" else (f"{2 * k}×BSF", "f_c")
            names += [carrier, f"{carrier} − {side}", f"{carrier} + {side}"]
    return names


def _overrides(kind: str, seed: int) -> list[str]:
    faults = [] if kind == "healthy" else runs.spall(kind)
    return faults + runs.cage_slip() + [f"faults.seed:={seed}"]


def _peak_check(case_freq: float, peak: float, name: str) -> Check:
    return Check(f"{name} peak within {100 * PEAK_TOLERANCE:g} % of theory", _hz(case_freq),
                 f"{_hz(peak)} ({fmt_pct(pct(peak, case_freq))})",
                 abs(peak - case_freq) <= PEAK_TOLERANCE * case_freq)


def _bands_check(name: str, levels_db: list[float]) -> Check:
    return Check(f"{name} ≥ {BAND_DB:g} dB above the local floor", "yes",
                 " / ".join(f"{v:.1f} dB" for v in levels_db),
                 min(levels_db) >= BAND_DB)


def _monitor_check(analysis: Analysis, expected: str | None) -> Check:
    a = analysis.assessment
    want = "OK" if expected is None else f"WARN or ERROR, {FAULTS[expected][0]}"
    ok = a.status == "OK" if expected is None else a.status != "OK" and a.fault == expected
    return Check("monitor status (default thresholds)", want, f"{a.status}: {a.reason}", ok)


def _statements(kind: str, freqs: CharacteristicFrequencies, analysis: Analysis, floor: float
                ) -> tuple[Check, ...]:
    levels, kurt = analysis.levels, analysis.band_passed.kurtosis
    f, S = analysis.spectrum.f, analysis.spectrum.S
    rows = []
    if kind == "outer_race":
        db, peak = runs.line_db(f, S, freqs.bpfo, floor, PEAK_TOLERANCE)
        rows += [_peak_check(freqs.bpfo, peak, "BPFO"),
                 Check(f"BPFO ≥ {LINE_DB:g} dB above the median floor over 0–"
                       f"{FLOOR_SPAN:g} BPFO", "yes", f"{db:.1f} dB", db >= LINE_DB)]
        harmonics = [runs.line_db(f, S, k * freqs.bpfo, floor, PEAK_TOLERANCE)[0]
                     for k in (2, 3)]
        rows.append(Check(f"2×, 3× BPFO ≥ {BAND_DB:g} dB above that floor", "yes",
                          " / ".join(f"{v:.1f} dB" for v in harmonics),
                          min(harmonics) >= BAND_DB))
    elif kind == "inner_race":
        bands = levels["bpfi"].bands[:3]
        rows += [_peak_check(freqs.bpfi, bands[0].peak_hz, "BPFI"),
                 _bands_check("BPFI, BPFI − f_s, BPFI + f_s", [b.level_db for b in bands])]
    elif kind == "ball":
        bands = levels["bsf"].bands[:3]
        rows += [_peak_check(2.0 * freqs.bsf, bands[0].peak_hz, "2×BSF"),
                 _bands_check("2×BSF, 2×BSF − f_c, 2×BSF + f_c", [b.level_db for b in bands])]
    if kind == "healthy":
        lo, hi = KURTOSIS_HEALTHY
        rows.append(Check("band-passed kurtosis", f"3 ± {(hi - lo) / 2:g}", f"{kurt:.2f}",
                          lo <= kurt <= hi))
    else:
        rows.append(Check("band-passed kurtosis", f"> {KURTOSIS_FAULT:g}", f"{kurt:.1f}",
                          kurt > KURTOSIS_FAULT))
    rows.append(_monitor_check(analysis, EXPECTED[kind]))
    return tuple(rows)


def envelope_case(kind: str, seconds: float = RECORD, seed: int = 0,
                  settings: Settings = Settings()) -> EnvelopeCase:
    """The default spindle at 1000 rpm with gravity, 1 % cage slip on both bearings and
    accelerometer noise (``faults.seed`` = ``seed``), a 1 mm × 20 µm spall of ``kind`` on the
    left bearing (the inner race under the 200 N radial cutting force), ``seconds`` of
    :data:`SENSOR` analysed by the monitor with ``settings`` (and without pre-whitening)."""
    wrench = runs.CUTTING_FORCE if kind == "inner_race" else (0.0,) * 5
    sim, s = runs.record(_overrides(kind, seed), seconds, wrench=wrench)
    freqs = runs.fault_frequencies(sim)
    x = runs.accelerometer(sim, s, SENSOR)
    analysis = analyse(x, sim.sample_rate, freqs, settings)
    plain = analyse(x, sim.sample_rate, freqs, replace(settings, prewhiten=False))
    f, S = analysis.spectrum.f, analysis.spectrum.S
    floor = float(np.median(S[(f > 0.0) & (f <= FLOOR_SPAN * freqs.bpfo)]))
    conditions = (f"{runs.SPEED_RPM:g} rpm, gravity, cage slip {100 * runs.CAGE_SLIP:g} %, "
                  f"seed {seed}, {seconds:g} s"
                  + (f", {-runs.CUTTING_FORCE[1]:g} N radial cutting force"
                     if kind == "inner_race" else ""))
    statements = _statements(kind, freqs, analysis, floor)
    return EnvelopeCase(kind, conditions, SENSOR, freqs, analysis, plain, floor, statements,
                        held(f"envelope, {KINDS[kind]}", statements))


@dataclass(frozen=True)
class HealthySeeds:
    """The healthy case over ``seeds``: per seed the highest fault band's level (``max_db``,
    dB over its local floor), the band-passed ``kurtosis``, the monitor's ``status`` and its
    status without pre-whitening (``plain_status``); ``checks``."""

    seeds: tuple[int, ...]
    max_db: np.ndarray
    kurtosis: np.ndarray
    status: tuple[str, ...]
    plain_status: tuple[str, ...]
    checks: tuple[Check, ...]


def healthy_seeds(seeds: int = HEALTHY_SEEDS, seconds: float = RECORD,
                  progress: Progress = _quiet) -> HealthySeeds:
    """The healthy case with ``seeds`` noise and slip seeds: false alarms and kurtosis."""
    progress(f"healthy, {seeds} seeds × {seconds:g} s")
    cases = [envelope_case("healthy", seconds, seed) for seed in range(seeds)]
    max_db = np.array([max(v.level_db for v in c.analysis.levels.values()) for c in cases])
    kurt = np.array([c.kurtosis for c in cases])
    status = tuple(c.analysis.assessment.status for c in cases)
    plain = tuple(c.plain.assessment.status for c in cases)
    alarms = sum(s != "OK" for s in status)
    lo, hi = KURTOSIS_HEALTHY
    checks = (Check(f"healthy, {seeds} seeds: monitor WARN or ERROR", "in ≤ 1 seed",
                    f"in {alarms}", alarms <= 1),
              Check(f"healthy, {seeds} seeds: band-passed kurtosis", f"3 ± {(hi - lo) / 2:g}",
                    f"{kurt.min():.2f} … {kurt.max():.2f}",
                    bool(np.all((kurt >= lo) & (kurt <= hi)))),
              Check(f"healthy, {seeds} seeds: a fault band ≥ {BAND_DB:g} dB", "in ≤ 1 seed "
                    "(averaged 1 Hz spectra)", f"in {int(np.sum(max_db >= BAND_DB))} "
                    f"(highest {max_db.max():.1f} dB)", None),
              Check(f"healthy, {seeds} seeds, no pre-whitening: WARN or ERROR", "",
                    f"in {sum(s != 'OK' for s in plain)}", None))
    return HealthySeeds(tuple(range(seeds)), max_db, kurt, status, plain, checks)


@dataclass(frozen=True)
class WavinessRow:
    """One of Wardle's rules: the ``fault``, the ``direction`` of the expected line
    ('radial' F_x or 'axial' F_z), its ``rule`` (text) and ``expected_hz``, the strongest
    line found there (``found_hz``), the other direction's amplitude at that frequency over
    it (``other_ratio``; NaN for the ball diameters), ``passed``."""

    fault: str
    direction: str
    rule: str
    expected_hz: float
    found_hz: float
    other_ratio: float
    passed: bool


#: Wardle's rules on the left bearing (Nb = 16): (race, order, radial?)
WAVINESS_CASES = (("outer", 15, True), ("outer", 17, True), ("outer", 16, False),
                  ("inner", 15, True), ("inner", 17, True), ("inner", 16, False))
BALL_DIAMETER_STD = 1.0e-6  # m


def waviness_rows(seconds: float = 2.0, progress: Progress = _quiet) -> tuple[WavinessRow, ...]:
    """Wardle's rules without gravity and unbalance: outer-race order Nb ± 1 → radial at
    Nb f_c, order Nb → axial at Nb f_c; inner-race order Nb ∓ 1 → radial at BPFI ∓ f_s, order
    Nb → axial at BPFI; ball-diameter deviations → lines at multiples of f_c."""
    rows = []
    for race, order, radial in WAVINESS_CASES:
        progress(f"{race}-race waviness, order {order}, {seconds:g} s")
        spectra = runs.load_spectra(runs.waviness(race, order), seconds)
        fr = runs.fault_frequencies(spectra.simulator)
        nb = spectra.simulator.rotor.bearings[0].config.ball_count
        if race == "outer":
            expected, rule = fr.bpfo, "Nb f_c"
        else:
            expected = fr.bpfi + (order - nb) * fr.f_s
            rule = {-1: "BPFI − f_s", 0: "BPFI", 1: "BPFI + f_s"}[order - nb]
        here, other = (0, 2) if radial else (2, 0)
        found, amplitude = spectra.strongest(here)
        ratio = spectra.at(other, found) / amplitude
        rows.append(WavinessRow(f"{race} race, order {order}", "radial" if radial else "axial",
                                rule, expected, found, ratio,
                                abs(found - expected) <= PEAK_TOLERANCE * expected
                                and ratio < 0.01))
    progress(f"ball diameters, std {BALL_DIAMETER_STD * 1e6:g} µm, {seconds:g} s")
    spectra = runs.load_spectra([f"bearings.{runs.BEARING}.faults.ball_diameter_std:="
                                 f"{BALL_DIAMETER_STD!r}"], seconds)
    f_c = runs.fault_frequencies(spectra.simulator).f_c
    found, _ = spectra.strongest(0)
    k = max(1, round(found / f_c))
    rows.append(WavinessRow(f"ball diameters, std {BALL_DIAMETER_STD * 1e6:g} µm", "radial",
                            f"k f_c (k = {k})", k * f_c, found, math.nan,
                            abs(found - k * f_c) <= 0.5 / seconds + 1e-3 * found))
    return tuple(rows)


@dataclass(frozen=True)
class StiffnessComparison:
    """K^cg_22 along a healthy run and one with the outer-race spall in the load zone:
    ``healthy`` and ``spall`` (fault_runs.StiffnessLine), ``ratio_db`` (spall's BPFO line over
    the healthy one's varying-compliance line, dB of power), ``drop`` (spall minimum /
    healthy minimum), ``checks``."""

    healthy: runs.StiffnessLine
    spall: runs.StiffnessLine
    ratio_db: float
    drop: float
    checks: tuple[Check, ...]


def k22_comparison(seconds: float = 2.0, progress: Progress = _quiet) -> StiffnessComparison:
    """The spall lowers the load-direction stiffness while a ball is over it (no slip)."""
    progress(f"K22 healthy and with the outer-race spall, 2 × {seconds:g} s")
    healthy, spall = runs.k22_line([], seconds), runs.k22_line(runs.spall("outer_race"), seconds)
    ratio = spall.bpfo_db - healthy.bpfo_db
    drop = spall.minimum / healthy.minimum
    checks = (Check("K22 BPFO line, spall over healthy", f"≥ {K22_RATIO_DB:g} dB",
                    f"{ratio:.1f} dB (×{10 ** (ratio / 20):.3g} in amplitude)",
                    ratio >= K22_RATIO_DB),
              Check("K22 minimum, spall over healthy", f"< {K22_DROP:g}", f"{drop:.3f}",
                    drop < K22_DROP))
    return StiffnessComparison(healthy, spall, ratio, drop, checks)


@dataclass(frozen=True)
class FaultsResult:
    """``cases`` (kind → EnvelopeCase, :data:`KINDS` order), ``healthy`` (HealthySeeds),
    ``waviness`` rows, ``stiffness`` (K22), ``record`` (s per envelope case) and the summary
    ``checks``."""

    cases: dict[str, EnvelopeCase]
    healthy: HealthySeeds
    waviness: tuple[WavinessRow, ...]
    stiffness: StiffnessComparison
    record: float
    checks: tuple[Check, ...]


def faults(progress: Progress = _quiet, *, record: float = RECORD,
           seeds: int = HEALTHY_SEEDS, load_record: float = 2.0) -> FaultsResult:
    """Envelope spectra of the healthy bearing and of each spall (``record`` s each), the
    healthy case over ``seeds`` seeds, Wardle's rules and K22 (``load_record`` s each). The
    keywords shorten the runs for tests; the report uses the defaults."""
    cases = {}
    for kind in KINDS:
        progress(f"envelope, {KINDS[kind]}, {record:g} s")
        cases[kind] = envelope_case(kind, record)
    healthy = healthy_seeds(seeds, record, progress)
    waviness = waviness_rows(load_record, progress)
    stiffness = k22_comparison(load_record, progress)
    checks = tuple(c.check for c in cases.values()) + healthy.checks[:2] + (
        Check("Wardle's rules and ball diameters", f"{len(waviness)} lines",
              f"{sum(r.passed for r in waviness)} of {len(waviness)} hold",
              all(r.passed for r in waviness)),) + stiffness.checks
    return FaultsResult(cases, healthy, waviness, stiffness, record, checks)
