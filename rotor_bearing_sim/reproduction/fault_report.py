"""The report's bearing-fault section: its Markdown (every threshold the prose names taken from
the monitor's defaults and the checks' constants) and its envelope-spectrum figures, from the
result of :func:`.fault_signatures.faults`. Draws with matplotlib (:mod:`rotor_bearing_sim.plots`),
unlike the rest of the package."""
from __future__ import annotations

import math
import os

import numpy as np

from .. import plots
from ..monitoring import FAULTS, Settings, fault_bands, highest_band_hz
from ..monitoring.faults import FLOOR_WIDTH
from . import fault_signatures
from .markdown import Section, mark, statements_table, table
from .text import fmt_pct, pct, si

#: the monitor's default analysis, whose settings the prose states
MONITOR = Settings()


def plot_envelope(ax, case: fault_signatures.EnvelopeCase, f_max: float,
                  prewhitened: bool = True) -> None:
    """The squared envelope spectrum of ``case`` (its monitor analysis, or the one without
    pre-whitening) in dB over its median over 0 … 10 BPFO, up to ``f_max`` Hz, each fault
    band's centre marked (solid: the fault frequency and its harmonics; dotted: the
    sidebands) in the colours of plots.FAULT_COLOURS."""
    a = case.analysis if prewhitened else case.plain
    f, S = a.spectrum.f, a.spectrum.S
    floor = float(np.median(S[(f > 0.0) & (f <= fault_signatures.FLOOR_SPAN
                                           * case.frequencies.bpfo)]))
    keep = (f > 0.0) & (f <= f_max)
    db = 10.0 * np.log10(np.maximum(S[keep], 1e-30 * floor) / floor)
    ax.plot(f[keep], db, color="0.15", lw=0.6)
    for key, families in fault_bands(case.frequencies, MONITOR.harmonics).items():
        for family in families:
            for i, centre in enumerate(family):
                ax.axvline(centre, color=plots.FAULT_COLOURS[key], lw=0.9 if i == 0 else 0.7,
                           ls="-" if i == 0 else ":", alpha=0.55, zorder=0)
    lo, hi = a.band_hz
    ax.set_title(f"{case.title} ({case.conditions}): band {lo / 1e3:.2f}–{hi / 1e3:.2f} kHz, "
                 f"band-passed kurtosis {a.band_passed.kurtosis:.1f}; monitor "
                 f"{a.assessment.status}: {a.assessment.reason}", loc="left", fontsize=8)
    ax.set_ylabel("dB re median")
    ax.set_ylim(min(-10.0, float(np.percentile(db, 1))), max(20.0, float(db.max()) + 5.0))
    ax.set_xlim(0.0, f_max)
    ax.grid(True, lw=0.3, alpha=0.5)


def _fault_legend(fig) -> None:
    handles = [plots.plt.Line2D([], [], color=plots.FAULT_COLOURS[k], lw=1.2,
                                label=f"{line} ({part})" + (", ±f_s" if k == "bpfi" else
                                                            ", ±f_c" if k == "bsf" else ""))
               for k, (part, line) in FAULTS.items()]
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=9,
               frameon=False, title="fault frequencies at α_p and harmonics "
               f"1–{MONITOR.harmonics} (dotted: sidebands)", title_fontsize=8)


def write_faults(res: fault_signatures.FaultsResult, out: str) -> Section:
    """The section's Markdown, and its two figures written into ``out``."""
    sec = Section("Bearing faults: envelope spectra of the housing accelerometer",
                  checks=res.checks)
    for part in (_setup, _levels, _bands, _case_checks, _healthy, _waviness, _stiffness):
        sec.body += part(res)
    for prewhitened, name in ((True, "faults_envelope.png"), (False, "faults_envelope_plain.png")):
        _envelope_figure(res, prewhitened, os.path.join(out, name))
    return sec


def _setup(res: fault_signatures.FaultsResult) -> list[str]:
    first = next(iter(res.cases.values()))
    fr, runs = first.frequencies, fault_signatures.runs
    return [f"The default spindle (grinding spindle of Table 6) at {runs.SPEED_RPM:g} rpm "
            f"with gravity, cage slip {100 * runs.CAGE_SLIP:g} % (both bearings) and "
            "accelerometer noise; on the left bearing a spall "
            f"{runs.SPALL_WIDTH * 1e3:g} mm wide, {runs.SPALL_DEPTH * 1e6:g} µm deep: on "
            "the outer race in the load zone (270°), on the inner race (with "
            f"{-runs.CUTTING_FORCE[1]:g} N radial cutting force at the nose, towards the "
            "load zone) or on one ball. Sensor "
            f"`{first.sensor}` (the housing along the load), {res.record:g} s per case at "
            f"{first.analysis.spectrum.f[-1] * 2 / 1e3:g} kHz after "
            f"{runs.SETTLE:g} s. Analysis as `rotor_bearing_sim.monitoring.analyse` does "
            "it (default `Settings`): cepstral pre-whitening, the band of the Fast "
            "Kurtogram (above and at least as wide as the highest fault band), the squared "
            "envelope spectrum of the whole record "
            f"({1.0 / res.record:g} Hz resolution), each band's peak within "
            f"±{100 * MONITOR.tolerance:g} % of its centre over the median within "
            f"±{100 * FLOOR_WIDTH:g} % (the local floor). Theory "
            "(`Bearing.operating_frequencies`, contact angle α_p): "
            f"f_s = {fr.f_s:.3f} Hz, FTF = f_c = {fr.f_c:.3f} Hz, BPFO = {fr.bpfo:.2f} Hz, "
            f"BPFI = {fr.bpfi:.2f} Hz, BSF = {fr.bsf:.2f} Hz.", "",
            "![Envelope spectra](faults_envelope.png)", "",
            "The same records without pre-whitening (`Settings(prewhiten=False)`):", "",
            "![Envelope spectra without pre-whitening](faults_envelope_plain.png)", ""]


def _levels(res: fault_signatures.FaultsResult) -> list[str]:
    rows = []
    for case in res.cases.values():
        for a, how in ((case.analysis, "default"), (case.plain, "no pre-whitening")):
            rows.append([case.title, how, f"{a.band_hz[0] / 1e3:.2f}–{a.band_hz[1] / 1e3:.2f}",
                         f"{a.raw.kurtosis:.2f}", f"{a.band_passed.kurtosis:.2f}"]
                        + [f"{a.levels[k].level_db:.1f}" for k in FAULTS]
                        + [f"{a.assessment.status}: {a.assessment.reason}"])
    return (["Per case the monitor's analysis (*default*) and, for comparison, the same "
             "with `Settings(prewhiten=False)`; levels in dB over the local floor:", ""]
            + table(["case", "analysis", "band (kHz)", "kurtosis raw", "kurtosis band-passed"]
                    + [f"{line}" for _part, line in FAULTS.values()] + ["monitor"], rows))


def _bands(res: fault_signatures.FaultsResult) -> list[str]:
    cases = list(res.cases.values())
    fr = cases[0].frequencies
    rows = []
    for key in FAULTS:
        for i, name in enumerate(fault_signatures.band_names(key)):
            bands = [c.analysis.levels[key].bands[i] for c in cases]
            rows.append([name, f"{bands[0].centre_hz:.2f}"]
                        + [f"{b.peak_hz:.2f} ({b.level_db:.1f})" for b in bands])
    return (["Every fault band of the default analysis: the theory's centre, and per case "
             f"the peak found within ±{100 * MONITOR.tolerance:g} % and its level over the "
             "local floor (dB):", ""]
            + table(["band", "theory (Hz)"] + [f"{c.title}: Hz (dB)" for c in cases], rows)
            + [f"For this bearing 2×BSF ({2 * fr.bsf:.2f} Hz) lies "
               f"{100 * (1 - 2 * fr.bsf / fr.bpfo):.1f} % below BPFO and 4×BPFO "
               f"({4 * fr.bpfo:.2f} Hz) near 3×BPFI ({3 * fr.bpfi:.2f} Hz): a strong line "
               "of one fault raises the neighbouring band of another (the skirt of the "
               "outer-race spall's BPFO line gives its 2×BSF band "
               f"{res.cases['outer_race'].analysis.levels['bsf'].level_db:.0f} dB); the "
               "monitor names the strongest fault.", ""])


def _case_checks(res: fault_signatures.FaultsResult) -> list[str]:
    out = []
    for case in res.cases.values():
        out += [f"Checks, {case.title} ({case.conditions}):", ""]
        out += statements_table(case.statements, "check", "theory")
    return out


def noise_peak_db(bins: int) -> float:
    """The expected largest of ``bins`` bins of a noise band's squared envelope spectrum over
    their median, dB: the bins are exponentially distributed (χ² with 2 degrees of freedom),
    whose largest of n has mean H_n (the n-th harmonic number) and whose median is ln 2, in
    units of their mean."""
    return 10.0 * math.log10(sum(1.0 / k for k in range(1, bins + 1)) / math.log(2.0))


def _healthy(res: fault_signatures.FaultsResult) -> list[str]:
    h = res.healthy
    fr = next(iter(res.cases.values())).frequencies
    bins = round(2.0 * MONITOR.tolerance * fr.bpfo * res.record)  # within ± tolerance of BPFO
    band_db, warn_db = fault_signatures.BAND_DB, MONITOR.thresholds.warn_db
    return ([f"### Healthy over {len(h.seeds)} seeds (noise and slip)", ""]
            + statements_table(h.checks, "check", "theory")
            + ["Highest fault band per seed (dB re local floor): "
               + ", ".join(f"{v:.1f}" for v in h.max_db) + f". The ≤ {band_db:g} dB check of "
               "a healthy bearing holds for spectra averaged over 1-s segments (1 Hz, "
               f"test/test_faults.py); at the monitor's {1.0 / res.record:g} Hz resolution "
               f"the largest of the ~{bins} noise bins within ±{100 * MONITOR.tolerance:g} % "
               f"of BPFO stands about {noise_peak_db(bins):.0f} dB above their median, which "
               f"the monitor's {warn_db:g} dB WARN threshold allows for.", "",
               "Pre-whitening and the ball: the cepstral pre-whitening that keeps a healthy "
               "bearing's ball-pass comb out of the monitor's envelope also flattens the "
               "ball spall's lines (2×BSF and its ±f_c sidebands stand tens of dB higher "
               "without it, see the second figure); its ±f_c sidebands are then only a few "
               f"dB above the floor, near the {band_db:g} dB of the check, and depend on the "
               "seed.", ""])


def _waviness(res: fault_signatures.FaultsResult) -> list[str]:
    return (["### Waviness (Wardle's rules) and ball diameters", "",
             f"Left bearing, amplitude {fault_signatures.runs.WAVINESS_AMPLITUDE * 1e6:g} µm, "
             "no gravity, no unbalance (a healthy bearing then shows no line); spectrum of "
             "the bearing load F_x (radial) or F_z (axial), 2 s.", ""]
            + table(["fault", "direction", "rule", "theory (Hz)", "strongest line (Hz)",
                     "error", "other direction / it", "agrees"],
                    [[r.fault, r.direction, r.rule, f"{r.expected_hz:.2f}",
                      f"{r.found_hz:.2f}", fmt_pct(pct(r.found_hz, r.expected_hz)),
                      "–" if math.isnan(r.other_ratio) else f"{r.other_ratio:.1e}",
                      mark(r.passed)] for r in res.waviness]))


def _stiffness(res: fault_signatures.FaultsResult) -> list[str]:
    k = res.stiffness
    return (["### K22 over an outer-race spall", "",
             "K^cg_22 (vertical) along 2 s at 1000 rpm with gravity, no slip: healthy vs "
             "the spall in the load zone; BPFO line = |FFT|² under a Hann window.", ""]
            + table(["run", "K22 min", "K22 peak to valley", "BPFO line (dB re 1 (N/m)²)"],
                    [[name, si(line.minimum, "N/m"), si(line.peak_to_valley, "N/m"),
                      f"{line.bpfo_db:.1f}"]
                     for name, line in (("healthy", k.healthy), ("spall", k.spall))])
            + statements_table(k.checks, "check", "theory")
            + ["The healthy bearing's balls all stay preloaded, so its varying compliance "
               "barely reaches K22: the ratio compares the spall's line with an almost "
               "empty bin.", ""])


def _envelope_figure(res: fault_signatures.FaultsResult, prewhitened: bool, path: str) -> None:
    first = next(iter(res.cases.values()))
    f_max = 1.08 * highest_band_hz(first.frequencies, MONITOR)
    fig, axes = plots.plt.subplots(len(res.cases), 1, figsize=(13.0, 2.6 * len(res.cases)),
                                   sharex=True, layout="constrained")
    for ax, case in zip(axes, res.cases.values()):
        plot_envelope(ax, case, f_max, prewhitened)
    axes[-1].set_xlabel("frequency (Hz)")
    fig.suptitle(f"Squared envelope spectra of the left bearing's housing accelerometer "
                 f"{first.sensor}, {fault_signatures.runs.SPEED_RPM:g} rpm, {res.record:g} s "
                 "per case, " + ("as the monitor analyses them (cepstral pre-whitening)"
                                 if prewhitened else "without pre-whitening"), fontsize=10)
    _fault_legend(fig)
    plots.save(fig, path, dpi=100)
