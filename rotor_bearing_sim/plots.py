"""PNG figures of a signal and its spectrum (matplotlib, Agg): time trace, amplitude spectrum
with the characteristic lines marked and named, x–y orbit (Fig 9a), spectrogram; squared
envelope spectra with the bearing fault bands marked, and the Fast Kurtogram.

Each ``plot_*`` function draws into a given Axes; :func:`analysis_figure` composes them and
:func:`spectrum_png` writes that of a :class:`log_analysis.SignalSpectrum`;
:func:`envelope_png` writes the envelope analysis of a log
(:class:`envelope_analysis.EnvelopeReport`), :func:`envelope_comparison_png` two of them side
by side (healthy and faulty).
Values are SI; axes show them with an SI prefix (µm, MN/m, ...).
"""
from __future__ import annotations

import math
import os
import re
from typing import TYPE_CHECKING, Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.transforms import blended_transform_factory  # noqa: E402

from .model import spectra  # noqa: E402
from .model.spectra import Peak, line_family  # noqa: E402

if TYPE_CHECKING:
    from .envelope_analysis import EnvelopeReport, SensorEnvelope
    from .frequencies import CharacteristicFrequencies
    from .log_analysis import SignalSpectrum
    from .monitoring import Kurtogram

_PREFIXES = {-12: "p", -9: "n", -6: "µ", -3: "m", 0: "", 3: "k", 6: "M", 9: "G"}
#: colour of each family of characteristic lines
FAMILY_COLOURS = {"shaft": "tab:blue", "bearing": "tab:red", "sideband": "tab:purple",
                  "natural": "tab:green"}
#: dB shown below the top of a dB axis (amplitude spectra: 120 dB = the 1e-6 of the log axis)
DB_RANGE = 120.0


def si_scale(values, unit: str) -> tuple[float, str]:
    """(factor, prefixed unit) so that ``values × factor`` has its largest magnitude in
    [1, 1000); no prefix for an empty unit or all-zero values."""
    peak = float(np.max(np.abs(values))) if np.size(values) else 0.0
    if not unit or not peak > 0.0 or not math.isfinite(peak):
        return 1.0, unit
    exp = min(max(3 * math.floor(math.log10(peak) / 3.0), -12), 9)
    return 10.0 ** -exp, _PREFIXES[exp] + unit


def pretty(name: str) -> str:
    """A line name as mathtext: '2f_o' → '$2f_o$', 'f_n3' → '$f_{n3}$', 'bpfi' → 'BPFI'."""
    prefix, _, base = name.rpartition(".")
    prefix = prefix + "." if prefix else ""
    if base in ("bpfi", "bsf"):
        return prefix + base.upper()
    return prefix + "$" + re.sub(r"f_(n\d+)", r"f_{\1}", base) + "$"


def trace_scale(x, unit: str) -> tuple[float, str]:
    """The SI prefix of a trace's variation about its mean (:func:`si_scale`): the one unit
    of its trace, its spectrum and its peak table."""
    x = np.asarray(x, dtype=float)
    return si_scale(x - x.mean(), unit)


def plot_trace(ax, t, x, name: str, unit: str, scale: tuple[float, str] | None = None) -> None:
    """x(t) minus its mean in ``scale`` (factor, prefixed unit; default
    :func:`trace_scale`), the mean given above the axes in the same unit."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    mean = float(x.mean())
    k, u = trace_scale(x, unit) if scale is None else scale
    ax.plot(t, (x - mean) * k, lw=0.6, color="0.15")
    ax.set_title(f"{name}: mean {mean * k:.4g} {u}".rstrip(), loc="left", fontsize=8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{name} − mean" + (f" ({u})" if u else ""))
    ax.set_xlim(t[0], t[-1])
    ax.grid(True, lw=0.3, alpha=0.5)


def _spread(xs: Sequence[float], gap: float) -> np.ndarray:
    """Label positions (axes fraction) near ``xs`` (ascending, in [0, 1]) at least ``gap``
    apart, kept inside [0, 1] when they fit."""
    pos = np.array(xs, dtype=float)
    for i in range(1, pos.size):
        pos[i] = max(pos[i], pos[i - 1] + gap)
    if pos.size and pos[-1] > 1.0:
        pos[-1] = 1.0
        for i in range(pos.size - 2, -1, -1):
            pos[i] = min(pos[i], pos[i + 1] - gap)
    return pos


#: font size (pt) of the names of lines above an axes
LINE_NAME_SIZE = 7.0


def name_lines(ax, names: Sequence[tuple[float, str, str, bool, int]]) -> float:
    """Write line names above ``ax``, rotated, each joined to its line at the top of the axes
    by a leader, none overlapping: ``names`` are (x in data units, text, colour, bold,
    priority); when they do not all fit side by side across the axes the names of the lowest
    priority (largest number) are left out. Returns the height (pt) the names take, for the
    title's pad."""
    x0, x1 = ax.get_xlim()
    inside = sorted((n for n in names if x0 <= n[0] <= x1), key=lambda n: n[0])
    width_pt = ax.figure.get_figwidth() * 72.0 * ax.get_position().width
    gap = 1.3 * LINE_NAME_SIZE / max(width_pt, 1.0)
    room = max(int(1.0 / gap), 1)
    if len(inside) > room:
        kept = sorted(inside, key=lambda n: (n[4], n[0]))[:room]
        inside = sorted(kept, key=lambda n: n[0])
    trans = blended_transform_factory(ax.transData, ax.transAxes)
    fractions = [(x - x0) / (x1 - x0) for x, *_ in inside]
    for (x, text, colour, bold, _), x_text in zip(inside, _spread(fractions, gap)):
        ax.annotate(text, xy=(x, 1.0), xycoords=trans, xytext=(x_text, 1.05),
                    textcoords="axes fraction", rotation=90, ha="center", va="bottom",
                    fontsize=LINE_NAME_SIZE, color=colour,
                    fontweight="bold" if bold else "normal", annotation_clip=False,
                    arrowprops=dict(arrowstyle="-", color=colour, lw=0.5, shrinkA=0,
                                    shrinkB=0))
    longest = max((len(re.sub(r"[$\\{}_^]", "", n[1])) for n in inside), default=0)
    return 0.62 * LINE_NAME_SIZE * longest + 14.0


def _rank(name: str) -> int:
    """Which line names give way first when not all fit: harmonics and sidebands before the
    fundamentals (1: f_s, f_c, f_o, BPFI, BSF, natural frequencies; then by harmonic order)."""
    base = name.rsplit(".", 1)[-1]
    order = re.match(r"\d+", base)
    if line_family(name) == "sideband":
        return 20
    return 1 if order is None else int(order.group())


def plot_spectrum(ax, frequencies_hz, amplitudes, name: str, unit: str, *,
                  lines: Mapping[str, float] | None = None, peaks: Sequence[Peak] = (),
                  log_amplitude: bool = False, db: bool = False, f_max: float | None = None,
                  table: int = 10, table_ax=None, scale: tuple[float, str] | None = None
                  ) -> None:
    """Amplitude spectrum up to ``f_max``, on a linear, ``log_amplitude`` or ``db`` axis (dB
    re the largest amplitude shown, DB_RANGE of it), in ``scale`` (factor, prefixed unit, as
    the trace's; default the prefix of the amplitudes shown). The ``lines`` in range are dotted
    verticals, named above the axes (colour by :func:`line_family`; bold when a peak carries
    the name); the ``table`` largest ``peaks`` are numbered markers, listed in ``table_ax`` (an
    Axes of their own, e.g. beside the spectrum; default: inside ``ax``)."""
    f = np.asarray(frequencies_hz, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    f_max = float(f[-1]) if f_max is None else min(float(f_max), float(f[-1]))
    band = f <= f_max
    k, u = si_scale(a[band][1:] if band.sum() > 1 else a, unit) if scale is None else scale
    top = float(a[band].max() * k) or 1.0
    if db:
        ref = top / k

        def scaled(v):
            return spectra.decibels(v, ref)
    else:
        def scaled(v):
            return np.asarray(v) * k
    ax.plot(f[band], scaled(a[band]), lw=0.8, color="0.1")
    ax.set_xlim(0.0, f_max)
    ax.set_xlabel("frequency (Hz)")
    if db:
        ax.set_ylabel(f"amplitude of {name} (dB re {top:.3g}" + (f" {u})" if u else ")"))
        ax.set_ylim(-DB_RANGE, 6.0)
    else:
        ax.set_ylabel(f"amplitude of {name}" + (f" ({u})" if u else ""))
        if log_amplitude:
            ax.set_yscale("log")
            ax.set_ylim(top * 1e-6, top * 3.0)
        else:
            ax.set_ylim(0.0, top * 1.12)
    ax.grid(True, lw=0.3, alpha=0.5)

    shown = {n: v for n, v in (lines or {}).items() if v <= f_max}
    listed = sorted((p for p in peaks if p.frequency_hz <= f_max),
                    key=lambda p: -p.amplitude)[:table]
    labelled = {p.label for p in listed if p.label}
    names = []
    for n, v in shown.items():
        colour = FAMILY_COLOURS[line_family(n)]
        strong = n in labelled
        ax.axvline(v, color=colour, lw=1.0 if strong else 0.6, ls=":",
                   alpha=0.95 if strong else 0.55)
        names.append((v, pretty(n), colour, strong, 0 if strong else _rank(n)))
    name_lines(ax, names)

    for i, p in enumerate(listed, 1):
        ax.plot(p.frequency_hz, scaled(p.amplitude), "v", ms=4.5, color="tab:orange", mec="0.2",
                mew=0.4)
        ax.annotate(str(i), (p.frequency_hz, scaled(p.amplitude)), xytext=(0, 4),
                    textcoords="offset points", ha="center", fontsize=7, color="0.2")
    families = [fam for fam in FAMILY_COLOURS if any(line_family(n) == fam for n in shown)]
    if families:
        handles = [plt.Line2D([], [], color=FAMILY_COLOURS[fam], ls=":", lw=1.2, label=fam)
                   for fam in families]
        ax.legend(handles=handles, loc="upper right", fontsize=7, framealpha=0.85,
                  title="lines", title_fontsize=7)
    if listed:
        _peak_table(ax if table_ax is None else table_ax, listed, k, u, inside=table_ax is None)


def _peak_table(ax, listed: Sequence[Peak], scale: float, unit: str, inside: bool) -> None:
    """The numbered peaks as a monospace table (inside ``ax`` at the top left, or filling an
    Axes of its own)."""
    if inside:
        x, box = 0.01, dict(fc="white", ec="0.7", alpha=0.85, boxstyle="round")
    else:
        ax.set_axis_off()
        x, box = 0.0, None
    head = f"amplitude ({unit})" if unit else "amplitude"
    w = max(len(head), 10)
    rows = ["peaks, largest first", f"{'#':>2} {'f (Hz)':>9} {head:>{w}}  line"]
    rows += [f"{i:>2} {p.frequency_hz:9.5g} {p.amplitude * scale:{w}.4g}  {p.label}"
             for i, p in enumerate(listed, 1)]
    ax.text(x, 0.98, "\n".join(rows), transform=ax.transAxes, va="top", ha="left",
            family="monospace", fontsize=7.5, bbox=box)


def plot_orbit(ax, x, y, unit: str = "m") -> None:
    """Orbit y against x (Fig 9a), equal axes, with start and end marked."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    k, u = si_scale(np.concatenate([x, y]), unit)
    ax.plot(x * k, y * k, lw=0.5, color="tab:blue")
    ax.plot(x[0] * k, y[0] * k, "o", ms=4, color="tab:green", label="start")
    ax.plot(x[-1] * k, y[-1] * k, "s", ms=4, color="tab:red", label="end")
    ax.set_xlabel(f"x ({u})")
    ax.set_ylabel(f"y ({u})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.08)
    ax.set_title("orbit of the mass centre", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, lw=0.3, alpha=0.5)


def plot_spectrogram(ax, frequencies_hz, times_s, amplitudes, *, f_max: float | None = None,
                     t0: float = 0.0, lines: Mapping[str, float] | None = None,
                     dynamic_range_db: float = 80.0) -> None:
    """Amplitude in dB relative to its maximum (``dynamic_range_db`` shown) over time
    (``t0`` + segment centres) and frequency; ``lines`` as faint horizontals."""
    f = np.asarray(frequencies_hz, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    f_max = float(f[-1]) if f_max is None else min(float(f_max), float(f[-1]))
    band = f <= f_max
    ref = float(a[band].max()) or 1.0
    db = 20.0 * np.log10(np.maximum(a[band], ref * 1e-12) / ref)
    mesh = ax.pcolormesh(t0 + np.asarray(times_s), f[band], db, shading="nearest",
                         vmin=-dynamic_range_db, vmax=0.0, cmap="magma", rasterized=True)
    for n, v in (lines or {}).items():
        if v <= f_max:
            ax.axhline(v, color=FAMILY_COLOURS[line_family(n)], lw=0.5, ls=":", alpha=0.7)
    ax.set_ylim(0.0, f_max)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("frequency (Hz)")
    ax.figure.colorbar(mesh, ax=ax, pad=0.01, label="dB re max")


def analysis_figure(t, x, frequencies_hz, amplitudes, *, name: str, unit: str, title: str = "",
                    lines: Mapping[str, float] | None = None, peaks: Sequence[Peak] = (),
                    log_amplitude: bool = False, db: bool = False, f_max: float | None = None,
                    orbit: tuple[np.ndarray, np.ndarray] | None = None,
                    spectrogram: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
                    ) -> Figure:
    """Time trace over the spectrum, both in the trace's unit (:func:`trace_scale`); ``orbit``
    (x, y in m) adds an orbit panel on the right, ``spectrogram`` (frequencies, times,
    amplitudes from spectra.spectrogram) a bottom panel."""
    heights = [1.0, 1.6] + ([1.3] if spectrogram is not None else [])
    fig = plt.figure(figsize=(13.0, 2.6 * sum(heights)), layout="constrained")
    grid = fig.add_gridspec(len(heights), 2, height_ratios=heights, width_ratios=[3.0, 1.1])
    scale = trace_scale(x, unit)
    plot_trace(fig.add_subplot(grid[0, 0]), t, x, name, unit, scale)
    spec_ax = fig.add_subplot(grid[1, 0] if orbit is not None else grid[1, :])
    plot_spectrum(spec_ax, frequencies_hz, amplitudes, name, unit, lines=lines, peaks=peaks,
                  log_amplitude=log_amplitude, db=db, f_max=f_max,
                  table_ax=fig.add_subplot(grid[0, 1]), scale=scale)
    if orbit is not None:
        plot_orbit(fig.add_subplot(grid[1, 1]), *orbit)
    if spectrogram is not None:
        plot_spectrogram(fig.add_subplot(grid[2, :]), *spectrogram, f_max=f_max,
                         t0=float(np.asarray(t)[0]), lines=lines)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def save(fig: Figure, path: str, dpi: int = 130) -> None:
    """Write ``fig`` as PNG and release it."""
    fig.savefig(path, dpi=dpi, format="png")
    plt.close(fig)


def _spectrum_range(result: "SignalSpectrum") -> float:
    """Nyquist, or 15 % above the highest peak or 2f_o if lower."""
    marks = [p.frequency_hz for p in result.peaks] + [result.lines.get("2f_o", 0.0)]
    nyquist = result.sample_rate_hz / 2.0
    return min(nyquist, 1.15 * max(marks)) if max(marks) > 0 else nyquist


def spectrum_png(result: "SignalSpectrum", path: str, *, orbit: bool = False,
                 spectrogram: bool = False, segment_s: float | None = None,
                 log_amplitude: bool = False, db: bool = False, f_max: float | None = None
                 ) -> None:
    """Write trace and spectrum of ``result`` as PNG; ``orbit`` adds the x–y orbit (ValueError
    if the signal has none), ``spectrogram`` a spectrogram with segments of ``segment_s`` s
    (default about 1/8 of the window; ValueError if it does not fit); ``log_amplitude`` or
    ``db`` the amplitude axis (:func:`plot_spectrum`). The spectrum ends at
    ``f_max`` Hz (default: 15 % above the highest peak or 2f_o, at most Nyquist)."""
    if orbit and result.orbit is None:
        raise ValueError(f"{result.topic} has no x and y columns for an orbit")
    spec = None
    if spectrogram:
        seg = None if segment_s is None else int(round(segment_s * result.sample_rate_hz))
        spec = spectra.spectrogram(result.values, result.sample_rate_hz, seg)
    speed = "" if result.speed_rpm is None else f", {result.speed_rpm:g} rpm"
    title = (f"{os.path.basename(result.log)}: {result.topic} {result.signal}{speed} — "
             f"{result.samples} samples at {result.sample_rate_hz:.6g} Hz, "
             f"resolution {result.frequency_resolution_hz:.3g} Hz, Hann window")
    top = (_spectrum_range(result) if f_max is None
           else min(f_max, result.sample_rate_hz / 2.0))
    fig = analysis_figure(
        result.t, result.values, result.frequencies_hz, result.amplitudes,
        name=result.signal, unit=result.unit, title=title, lines=result.lines,
        peaks=result.peaks, log_amplitude=log_amplitude, db=db, f_max=top,
        orbit=result.orbit if orbit else None, spectrogram=spec)
    save(fig, path)


# --- envelope spectra ------------------------------------------------------------------------
#: colour of each fault's bands (keys of monitoring.FAULTS)
FAULT_COLOURS = {"bpfo": "tab:red", "bpfi": "tab:blue", "bsf": "tab:green", "ftf": "tab:purple"}
#: dB shown below the top of an envelope spectrum's dB axis
ENVELOPE_DB_RANGE = 40.0


def envelope_range(freqs: "CharacteristicFrequencies", harmonics: int = 3) -> float:
    """Hz an envelope plot spans: 10 % above the highest fault band."""
    from .monitoring import fault_bands

    return 1.1 * max(c for families in fault_bands(freqs, harmonics).values()
                     for family in families for c in family)


def plot_envelope(ax, f, S, freqs: "CharacteristicFrequencies", *, name: str, unit: str = "",
                  levels=None, db: bool = True, f_max: float | None = None,
                  harmonics: int = 3, tolerance: float = 0.02) -> float:
    """Squared envelope spectrum ``S`` (power, unit⁴) over ``f`` (Hz) up to ``f_max`` (default
    :func:`envelope_range`), in dB re its median (the floor fault levels are measured from) or
    linear; the fault bands of ``freqs`` (:func:`monitoring.fault_bands`) shaded ±
    ``tolerance``: carriers (BPFO, BPFI, 2×BSF, FTF and harmonics) dashed and named above the
    axes (:func:`name_lines`), sidebands (BPFI ± f_s, 2×BSF ± f_c) dotted. ``levels``
    (:func:`monitoring.fault_levels`) go into the legend. Returns the names' height (pt)."""
    from .monitoring import FAULTS, fault_bands

    f = np.asarray(f, dtype=float)
    s = np.asarray(S, dtype=float)
    f_max = min(envelope_range(freqs, harmonics) if f_max is None else float(f_max),
                float(f[-1]))
    shown = (f > 0.0) & (f <= f_max)
    if db:
        floor = float(np.median(s[shown])) or 1.0
        y = spectra.decibels(s[shown], floor, power=True)
        ax.set_ylabel(f"{name} (dB re median)")
        ax.set_ylim(max(float(y.min()), -10.0), max(float(y.max()) + 8.0, ENVELOPE_DB_RANGE / 2))
    else:
        k, u = si_scale(s[shown], f"({unit})⁴" if unit else "")
        y = s[shown] * k
        ax.set_ylabel(f"{name}" + (f" ({u})" if u else ""))
        ax.set_ylim(0.0, float(y.max()) * 1.15 or 1.0)
    ax.plot(f[shown], y, lw=0.5, color="0.15")
    ax.set_xlim(0.0, f_max)
    ax.set_xlabel("envelope frequency (Hz)")
    ax.grid(True, lw=0.3, alpha=0.5)
    handles, names = [], []
    for key, families in fault_bands(freqs, harmonics).items():
        colour = FAULT_COLOURS[key]
        part, line = FAULTS[key]
        for k, family in enumerate(families, 1):
            for j, centre in enumerate(family):
                if centre > f_max:
                    continue
                ax.axvspan(centre * (1 - tolerance), centre * (1 + tolerance), color=colour,
                           alpha=0.12 if j == 0 else 0.06, lw=0)
                ax.axvline(centre, color=colour, lw=0.7, ls="--" if j == 0 else ":",
                           alpha=0.8 if j == 0 else 0.5)
                if j == 0:
                    text = line if k == 1 else (f"{2 * k}×BSF" if key == "bsf"
                                                else f"{k}×{line}")
                    names.append((centre, text, colour, False, k))
        level = "" if levels is None or key not in levels else f" {levels[key].level_db:+.0f} dB"
        handles.append(plt.Line2D([], [], color=colour, ls="--", lw=1.0,
                                  label=f"{part} ({line}){level}"))
    ax.legend(handles=handles, loc="upper right", fontsize=6.5, framealpha=0.85)
    return name_lines(ax, names)


def plot_kurtogram(ax, kurtogram: "Kurtogram", fs: float) -> None:
    """The Fast Kurtogram: spectral kurtosis over frequency (0 … fs/2) and level, its best
    band outlined, the colour scale in a bar beside it."""
    table = kurtogram.kurtosis
    image = ax.imshow(table, aspect="auto", origin="upper", cmap="viridis",
                      interpolation="nearest", extent=(0.0, fs / 2.0, table.shape[0] - 0.5, -0.5))
    ax.figure.colorbar(image, ax=ax, pad=0.01, label="spectral kurtosis")
    rows = list(kurtogram.levels)
    r = rows.index(kurtogram.level)
    lo, hi = kurtogram.band_hz
    ax.add_patch(matplotlib.patches.Rectangle((lo, r - 0.5), hi - lo, 1.0, fill=False,
                                              ec="white", lw=1.2))
    ax.set_yticks(range(len(rows)), [f"{v:.1f}" for v in rows], fontsize=6)
    ax.set_ylabel("level")
    ax.set_xlabel("frequency (Hz)")
    ax.set_title(f"kurtogram: {lo:.0f}–{hi:.0f} Hz, SK {kurtogram.max_kurtosis:.2g}",
                 fontsize=8)


def _sensor_title(report: "EnvelopeReport", sensor: "SensorEnvelope", when: str = "") -> str:
    a = sensor.analysis
    lo, hi = a.band_hz
    verdict = a.assessment.status + ("" if a.assessment.fault is None
                                     else f" {a.assessment.reason}")
    return (f"{when}{sensor.column} ({sensor.bearing}), band {lo:.0f}–{hi:.0f} Hz "
            f"({'given' if report.band else 'kurtogram'}): {verdict}")


def _plot_sensor(ax, report: "EnvelopeReport", sensor: "SensorEnvelope", db: bool,
                 f_max: float | None, when: str = "") -> None:
    a = sensor.analysis
    names = plot_envelope(ax, a.spectrum.f, a.spectrum.S, report.frequencies[sensor.bearing],
                          name=sensor.column, unit=report.unit, levels=a.levels, db=db,
                          f_max=f_max, harmonics=report.settings.harmonics,
                          tolerance=report.settings.tolerance)
    ax.set_title(_sensor_title(report, sensor, when), loc="left", fontsize=8, pad=names)


def _report_title(report: "EnvelopeReport") -> str:
    speed = "" if report.speed_rpm is None else f", {report.speed_rpm:g} rpm"
    return (f"{os.path.basename(report.log)}: {report.topic}{speed}, {report.start_s:.3g}–"
            f"{report.end_s:.3g} s, {report.samples} samples at {report.sample_rate_hz:.6g} Hz, "
            f"resolution {report.frequency_resolution_hz:.3g} Hz")


def envelope_png(report: "EnvelopeReport", path: str, *, db: bool = True,
                 f_max: float | None = None) -> None:
    """Write the envelope analysis ``report`` as PNG: per sensor its squared envelope
    spectrum with the fault bands (:func:`plot_envelope`, dB by default) and, when the
    kurtogram chose the band, the kurtogram beside it."""
    rows = len(report.sensors)
    kurt = report.band is None
    fig = plt.figure(figsize=(13.0, 2.7 * rows + 0.6), layout="constrained")
    grid = fig.add_gridspec(rows, 2 if kurt else 1, width_ratios=[3.0, 1.0] if kurt else None)
    for i, sensor in enumerate(report.sensors):
        _plot_sensor(fig.add_subplot(grid[i, 0]), report, sensor, db, f_max)
        if kurt:
            plot_kurtogram(fig.add_subplot(grid[i, 1]), sensor.analysis.kurtogram,
                           report.sample_rate_hz)
    fig.suptitle(_report_title(report), fontsize=10)
    save(fig, path)


def envelope_comparison_png(before: "EnvelopeReport", after: "EnvelopeReport", path: str, *,
                            titles: tuple[str, str] = ("healthy", "faulty"), db: bool = True,
                            f_max: float | None = None) -> None:
    """Write two envelope analyses of the same sensors side by side as PNG (e.g. healthy and
    faulty), sensor by sensor, on the same axes."""
    rows = len(after.sensors)
    fig = plt.figure(figsize=(14.0, 2.5 * rows + 0.6), layout="constrained")
    grid = fig.add_gridspec(rows, 2)
    columns = {s.column: s for s in before.sensors}
    for i, sensor in enumerate(after.sensors):
        pair = []
        for j, (report, s) in enumerate(((before, columns.get(sensor.column)),
                                         (after, sensor))):
            ax = fig.add_subplot(grid[i, j])
            if s is not None:
                _plot_sensor(ax, report, s, db, f_max,
                             when=f"{titles[j]} {report.start_s:.3g}–{report.end_s:.3g} s: ")
                pair.append(ax)
        low = min(ax.get_ylim()[0] for ax in pair)
        high = max(ax.get_ylim()[1] for ax in pair)
        for ax in pair:
            ax.set_ylim(low, high)
    fig.suptitle(f"{os.path.basename(after.log)}: squared envelope spectra of "
                 f"{after.topic}, {titles[0]} and {titles[1]}", fontsize=10)
    save(fig, path)
