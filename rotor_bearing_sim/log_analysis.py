"""The spectrum of one recorded signal of the twin: a column of a sample-array topic, or an
element of K^cg / D^cg, in a time window of a log (:class:`logs.McapLog`). As the paper's
(Section 3.4): zero mean, Hann window, single-sided amplitude (:mod:`model.spectra`); peaks named
after the characteristic lines and natural frequencies of the ``spindle_config`` recorded at the
window's start (:func:`model.studies.spindle_lines`). What ``spindle_fft`` prints and plots and
``spindle_demo`` summarises.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from .interface import (
    POSE,
    SAMPLES_SUFFIX,
    STIFFNESS,
    STIFFNESS_SAMPLES,
    stiffness_column,
)
from .logs import LogError, McapLog, config_at, element_name, element_unit, parse_element
from .model import spectra, studies
from .model.spectra import Peak
from .model.studies import Mode

#: fewest samples in a window
MIN_SAMPLES = 16
DEFAULT_COLUMN = "y"
#: the bearing lines' relative spread per unit of cage slip (its standard deviation): ±2σ
SLIP_SPREAD = 2.0


@dataclass(frozen=True)
class SignalSpectrum:
    """A signal of a log over its window and its spectrum. ``time_source``: 't' (simulation
    time of the rows) or 'publish_time' (matrix messages, wall clock). ``lines`` (Hz) and
    ``modes`` come from the recorded configuration (empty without one); ``orbit`` is the
    window's (x, y) in m if the topic has those columns."""

    log: str
    topic: str
    signal: str
    unit: str
    time_source: str
    t: np.ndarray
    values: np.ndarray
    sample_rate_hz: float
    frequencies_hz: np.ndarray
    amplitudes: np.ndarray
    peaks: list[Peak]
    speed_rpm: float | None = None
    lines: dict[str, float] = field(default_factory=dict)
    modes: list[Mode] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    orbit: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def samples(self) -> int:
        return int(self.t.size)

    @property
    def frequency_resolution_hz(self) -> float:
        return self.sample_rate_hz / self.samples

    def as_dict(self) -> dict:
        """The JSON result of ``spindle_fft --json``."""
        return {
            "log": self.log, "topic": self.topic, "signal": self.signal, "unit": self.unit,
            "time_source": self.time_source, "start_s": float(self.t[0]),
            "end_s": float(self.t[-1]), "samples": self.samples,
            "sample_rate_hz": self.sample_rate_hz,
            "frequency_resolution_hz": self.frequency_resolution_hz,
            "speed_rpm": self.speed_rpm,
            "peaks": [p.as_dict() for p in self.peaks],
            "characteristic_frequencies_hz": self.lines,
            "natural_modes": [{"name": m.name, "frequency_hz": m.frequency_hz, "kind": m.kind,
                               "whirl": m.whirl} for m in self.modes],
            "warnings": self.warnings,
        }


def default_matrix_topic(log: McapLog) -> str:
    """K^cg in simulation time (``stiffness/samples``) if recorded, else ``stiffness``."""
    try:
        return log.resolve(STIFFNESS_SAMPLES)
    except LogError:
        return STIFFNESS


def _signal(log: McapLog, topic: str | None, column: str | None, element: str | None):
    """(topic, name, unit, t, values, log_time_ns, time source, orbit series or None)."""
    if element is not None:
        row, col = parse_element(element)
        name = log.resolve(topic or default_matrix_topic(log))
        if name.rstrip("/").endswith("/" + SAMPLES_SUFFIX):
            table = log.array(name)
            return (name, element_name(name, row, col), element_unit(name, row, col), table.t,
                    table.column(stiffness_column(row, col)), table.log_time_ns, "t", None)
        series = log.matrices(name)
        return (name, element_name(name, row, col), element_unit(name, row, col), series.t,
                series.element(row, col), series.log_time_ns, "publish_time", None)
    table = log.array(topic or POSE)
    if "t" not in table.columns:
        raise LogError(f"topic {table.topic} has no t column to time its rows")
    if column is None:  # y, or the first signal of a topic without one (accelerometers)
        column = DEFAULT_COLUMN if DEFAULT_COLUMN in table.columns or len(table.columns) < 2 \
            else next(c for c in table.columns if c != "t")
    orbit = table if {"x", "y"} <= set(table.columns) else None
    return (table.topic, column, table.unit(column), table.t, table.column(column),
            table.log_time_ns, "t", orbit)


def _sample_rate(topic: str, t: np.ndarray, source: str, warnings: list[str]) -> float:
    if source == "t":
        try:
            return spectra.uniform_sample_rate(t)
        except ValueError as e:
            raise LogError(f"{topic}: {e}; choose a window inside one stretch") from None
    if not t[-1] > t[0]:
        raise LogError(f"{topic}: the messages' time stamps do not advance")
    dt = np.diff(t)
    jitter = float(np.std(dt) / np.mean(dt))
    warnings.append(f"{topic} carries no simulation time: timed by its publish times "
                    "(wall clock)" + (f", whose steps vary by {100 * jitter:.1f} % RMS "
                                      "(taken as uniform)" if jitter > 0.01 else ""))
    return (t.size - 1) / float(t[-1] - t[0])


class _Widths:
    """How far from a line (Hz) a peak still sits on it: ``bins_hz`` (a few frequency bins)
    for the shaft's harmonics, which the cage does not move; for the bearing lines, their
    sidebands and the natural frequencies (seen through the bearing lines that cross them)
    also ``spread`` × the line's frequency, the smearing of a slipping cage."""

    def __init__(self, bins_hz: float, spread: float):
        self.bins_hz, self.spread = bins_hz, spread

    def of(self, name: str, f_hz: float) -> float:
        if spectra.line_family(name) == "shaft":
            return self.bins_hz
        return max(self.bins_hz, self.spread * f_hz)

    def around(self, f_hz: float) -> float:
        """Peaks closer than this to a larger one are the same smeared line."""
        return max(self.bins_hz, self.spread * f_hz)


def _distinct(peaks: list[Peak], widths: _Widths) -> list[Peak]:
    """The peaks (largest first), each dropped that lies within :meth:`_Widths.around` of a
    larger one kept: one peak per line however many local maxima a smeared line has."""
    kept: list[Peak] = []
    for p in peaks:
        if all(abs(p.frequency_hz - k.frequency_hz) > widths.around(k.frequency_hz)
               for k in kept):
            kept.append(p)
    return kept


def _harmonics_present(peaks: Sequence[Peak], lines: dict[str, float],
                       widths: _Widths) -> dict[str, float]:
    """``lines`` with every harmonic n·f_o (BPFO) beyond those listed that a peak sits on,
    named as :func:`model.spectra.characteristic_lines` names them ('9f_o', 'left.12f_o')."""
    out = dict(lines)
    fundamentals = {n: v for n, v in lines.items() if n.rsplit(".", 1)[-1] == "f_o"}
    for p in peaks:
        for name, f in fundamentals.items():
            prefix, _, base = name.rpartition(".")
            n = round(p.frequency_hz / f)
            harmonic = f"{prefix + '.' if prefix else ''}{n}{base}"
            if n > 1 and harmonic not in out and \
                    abs(p.frequency_hz - n * f) <= widths.of(harmonic, n * f):
                out[harmonic] = n * f
    return dict(sorted(out.items(), key=lambda kv: kv[1]))


def _one_per_line(peaks: list[Peak]) -> list[Peak]:
    """The labelled peaks (largest first) without those named after a line a larger one
    already carries."""
    named: set[str] = set()
    out = []
    for p in peaks:
        if p.label not in named:
            out.append(p)
            named |= {p.label} - {""}
    return out


def _label(p: Peak, lines: dict[str, float], widths: _Widths) -> Peak:
    """``p`` named after the nearest line it sits on (:meth:`_Widths.of`), else ''."""
    near = [(abs(p.frequency_hz - v), n) for n, v in lines.items()
            if abs(p.frequency_hz - v) <= widths.of(n, v)]
    return replace(p, label=min(near)[1] if near else "")


def analyse(log: McapLog | str | os.PathLike, *, topic: str | None = None,
            column: str | None = None, element: str | None = None,
            start_s: float | None = None, end_s: float | None = None, max_peaks: int = 12,
            tolerance_bins: float = 1.5, harmonics: int = 4, sidebands: int = 2,
            f_max: float | None = None) -> SignalSpectrum:
    """The spectrum of ``column`` (default y, or the first after t of a topic without y, as
    ``accelerometers``; unit m/s² there) of array ``topic`` (default mass_center/pose), or
    of matrix ``element`` ('I,J' as in K_IJ, or two DOF names) of ``topic`` (default
    stiffness/samples if recorded, else stiffness), over [``start_s``, ``end_s``] (s of the
    signal's time; default all). The ``max_peaks`` largest distinct peaks up to ``f_max`` Hz
    (one per line: the local maxima of a line smeared by cage slip count once) carry the name
    of the nearest line they sit on, within ``tolerance_bins`` frequency bins, and for the
    bearing lines also within the spread of the configured cage slip (±``SLIP_SPREAD`` of its
    standard deviation); lines n·f_s, n·f_o up to n = ``harmonics`` and every higher n·f_o
    a peak sits on, f_o ± n·f_s up to n = ``sidebands``. Raises
    :class:`LogError`."""
    if start_s is not None and end_s is not None and not start_s < end_s:
        raise LogError(f"window start {start_s:g} s must be below its end {end_s:g} s")
    if max_peaks < 1 or harmonics < 0 or sidebands < 0 or not tolerance_bins > 0.0:
        raise LogError("max_peaks must be at least 1, harmonics and sidebands at least 0, "
                       "tolerance_bins positive")
    if not isinstance(log, McapLog):
        log = McapLog(log)
    name, signal, unit, t, values, log_ns, source, table = _signal(log, topic, column, element)
    warnings = [f"{cut}: analysing those" for cut in log.truncations]
    lo = t[0] if start_s is None else start_s
    hi = t[-1] if end_s is None else end_s
    keep = (t >= lo) & (t <= hi)
    n = int(keep.sum())
    if n < MIN_SAMPLES:
        raise LogError(f"start/end window [{lo:g}, {hi:g}] s: {n} samples of {name}, need "
                       f"{MIN_SAMPLES} (the series spans {t[0]:g} to {t[-1]:g} s)")
    t, values, log_ns = t[keep], values[keep], log_ns[keep]
    if not np.all(np.isfinite(values)):
        raise LogError(f"{name} {signal}: NaN or infinite values in the window (diverged?)")
    rate = _sample_rate(name, t, source, warnings)
    freqs, amps = spectra.amplitude_spectrum(values, rate)

    configs = log.configs(near=name)
    cfg = config_at(configs, int(log_ns[0]))
    lines: dict[str, float] = {}
    modes: list[Mode] = []
    if cfg is None:
        warnings.append("no spindle_config in the log: peaks are not named")
    else:
        speeds = {c.speed_rpm for t_ns, c in configs if log_ns[0] < t_ns <= log_ns[-1]}
        if speeds - {cfg.speed_rpm}:
            warnings.append(f"speed changes within the window ({cfg.speed_rpm:g} → "
                            f"{', '.join(f'{s:g}' for s in sorted(speeds))} rpm): lines are "
                            f"for {cfg.speed_rpm:g} rpm")
        if source != "t" and cfg.twin.real_time_factor != 1.0:
            warnings.append(f"the twin ran at real_time_factor {cfg.twin.real_time_factor:g}: "
                            "publish-time frequencies are not simulation frequencies")
        lines, modes = studies.spindle_lines(cfg, harmonics=harmonics, sidebands=sidebands,
                                             f_max=rate / 2.0)
    slip = 0.0 if cfg is None else max(b.faults.cage_slip for b in cfg.bearings)
    widths = _Widths(tolerance_bins * rate / n, SLIP_SPREAD * slip)
    candidates = _distinct(spectra.find_peaks(freqs, amps, max_peaks=None, f_max=f_max),
                           widths)
    lines = _harmonics_present(candidates[:2 * max_peaks], lines, widths)
    peaks = _one_per_line([_label(p, lines, widths) for p in candidates])[:max_peaks]
    orbit = None if table is None else (table.column("x")[keep], table.column("y")[keep])
    return SignalSpectrum(
        os.fspath(log.path), name, signal, unit, source, t, values, rate, freqs, amps, peaks,
        None if cfg is None else cfg.speed_rpm, lines, modes, warnings, orbit)

