"""``spindle_reproduce``: the paper reproduction report.

    spindle_reproduce --out DIR [--only NAME ...]

Writes ``DIR/REPORT.md`` and PNG figures: every number beside the paper's value and the error,
on the shipped configurations of the paper's Tables 3, 4 and 6. Items (``--only`` runs some):
``tables`` (Tables 8–10, both preload equations), ``fig6`` (Table 3 bearing over one
revolution), ``fig7`` (SKF 6002 rotor spectrum, Table 5), ``fig8`` (frequencies vs preload),
``figs9-11`` (time-varying vs standard vs diagonal stiffness, Nb 5 and 16), ``figs12-13``
(cutting force at the nose: K35 and the axial acceleration), ``campbell``. The studies are the
functions of :mod:`rotor_bearing_sim.model.studies`; this module runs them and draws.
Progress goes to stderr.
"""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .. import plots
from ..config import DOF_NAMES, SpindleConfig, load_config, shipped_config
from ..logs import element_unit
from ..model import EquilibriumError, Rotor, modal_analysis
from ..model import studies
from ..model.dynamics import DivergenceError, Simulator
from ..model.rotor import shaft_speed
from ..model.spectra import amplitude_spectrum, characteristic_lines, find_peaks, label_peaks
from . import common

PROG = "spindle_reproduce"
PAPER = "Time-varying total stiffness matrix of a rigid machine spindle-angular contact ball " \
        "bearings assembly (shared/paper/spindle-acbb-time-varying-stiffness.md)"

# --- the paper's numbers ---------------------------------------------------------------------
#: Tables 8-10 (Damro-1 columns), ascending: axial, bounce ×2, rock ×2 (Hz)
TABLES = {
    ("8", "full", 0.0): (431.719, 1012.767, 1012.767, 1561.536, 1561.536),
    ("9", "full", 1000.0): (431.719, 1012.693, 1012.841, 1560.902, 1562.171),
    ("10", "diagonal", 0.0): (431.719, 1083.251, 1083.251, 1513.493, 1513.493),
    ("10", "diagonal", 1000.0): (431.719, 1083.251, 1083.251, 1512.785, 1514.201),
}
TABLE_8_EXACT = (431.719, 1012.767, 1561.536)  # Eq 68: axial, bounce, rock (Hz)
EXPERIMENT_1000_RPM = {"bounce": 1050.0, "rock": 1590.0}  # Refs [16, 51], Table 9 (Hz)
PAPER_EXPERIMENT_ERRORS = {("9", "bounce"): 3.553, ("9", "rock"): 1.830,
                           ("10", "bounce"): -3.167, ("10", "rock"): 4.856}  # %
FIG6_PERIOD = 0.00433  # s, Section 3.2
FIG6_FREQUENCY = 230.947  # Hz, 1/period as the paper quotes it
FIG6_F_O = 230.625  # Hz
FIG6_F_C = 25.625  # Hz
FIG6_DISPLACEMENT = (0.0, -0.061e-3, 0.0, 0.0, 0.0)  # q^b: e_y = -0.061 mm
FIG7_F_S = 33.333  # Hz (Table 5)
FIG7_F_O = 119.617  # Hz (Table 5)
FIG7_AMPLITUDE = 0.035e-6  # m, dominant f_s line (paper); Tiwari [50] Fig 19: ~0.0325 um
FIG7_TIWARI_AMPLITUDE = 0.0325e-6
#: Table 5: line → (seen in the paper's Fig 7, seen in Tiwari's Fig 19); None = not listed
TABLE_5 = {"f_o-3f_s": (True, False), "f_s": (True, True), "f_o-2f_s": (True, True),
           "2f_s": (True, None), "f_o-f_s": (True, True), "3f_s": (True, True),
           "f_o": (True, True), "f_o+f_s": (True, True), "f_o+2f_s": (True, True)}
FIG11_RATIO = 0.132  # f_o amplitude of K35 with K_inc dynamics / with K^cg (Section 3.4.2)
FIG12_AXIAL = 279.84  # Hz, f^a of Fig 12(b)

# --- the paper's cases -----------------------------------------------------------------------
RESPONSE_RPM = 300.0  # Section 3.4.2
RESPONSE_PRELOAD = 70.0  # N
RESPONSE_DAMPING = 40.0  # N·s/m per ball contact
ECCENTRICITY = 18e-6  # m, mu_a = mu_b
BELT_FORCE = 203.0  # N at 9.87° to +X_s, at the mass centre (Figs 9-11)
BELT_ANGLE_DEG = 9.87
CUTTING_FORCE = (50.0, 0.0, 0.0, 0.0, 0.0)  # N at the cutting nose, +X_s (Figs 12-13)
SETTLE = 3.0  # s simulated and dropped before a record (the axial mode decays in ~0.4 s)
RECORD = 8.0  # s analysed: 0.125 Hz resolution, 40 revolutions at 300 rpm
TRACE = 1.0  # s of the record shown in time plots
MATRIX_RATE = 3200.0  # Hz, K^cg along the responses: above twice every natural frequency
FIG7_SETTLE, FIG7_RECORD = 1.0, 8.0  # s
VISIBLE_DB = 10.0  # a line is visible at ≥ this many dB above the local floor ...
VISIBLE_RANGE = 1e-4  # ... and ≥ this fraction of the spectrum's largest amplitude (80 dB)
K_ELEMENTS = ((0, 0), (2, 2), (3, 3), (0, 1), (2, 4), (3, 4))  # K11 K33 K44 K12 K35 K45
FORMULATION_LABELS = {"time_varying": r"time-varying $K^{cg}$",
                      "standard": r"standard $K^{cg}_{std}$",
                      "diagonal": r"diagonal $K^{cg}_{inc}$ dynamics"}
FORMULATION_NAMES = {"time_varying": "time-varying", "standard": "standard",
                     "diagonal": "diagonal"}
STYLES = {"time_varying": dict(color="tab:red", lw=0.9),
          "standard": dict(color="0.15", lw=1.0),
          "diagonal": dict(color="tab:blue", lw=0.8, ls="--")}


def grinding_spindle() -> SpindleConfig:
    return load_config(shipped_config("grinding_spindle.yaml"))


def response_config(ball_count: int, belt: bool) -> SpindleConfig:
    """The grinding spindle of Section 3.4.2: 300 rpm, 70 N preload, C_v 40 N·s/m,
    μa = μb = 18 µm, gravity; with ``belt`` the 203 N force at 9.87° to +X_s (Figs 9-11)."""
    cfg = studies.set_bearings(grinding_spindle(), preload=RESPONSE_PRELOAD,
                               ball_count=ball_count, damping=RESPONSE_DAMPING)
    angle = math.radians(BELT_ANGLE_DEG)
    force = [BELT_FORCE * math.cos(angle), BELT_FORCE * math.sin(angle)] if belt else [0.0, 0.0]
    return cfg.with_parameters(**{"speed_rpm": RESPONSE_RPM,
                                  "rotor.eccentricity_a": ECCENTRICITY,
                                  "rotor.eccentricity_b": ECCENTRICITY,
                                  "rotor.static_force": force + [0.0, 0.0, 0.0]})


# --- report scaffolding ----------------------------------------------------------------------
@dataclass
class Section:
    """One item of the report: markdown lines and summary checks (what, paper, ours, agrees:
    True / False / None for 'no number to compare')."""

    title: str
    body: list[str] = field(default_factory=list)
    checks: list[tuple[str, str, str, bool | None]] = field(default_factory=list)

    def check(self, what: str, paper: str, ours: str, agrees: bool | None) -> None:
        self.checks.append((what, paper, ours, agrees))


class Progress:
    """Progress lines on stderr with the elapsed time."""

    def __init__(self, total: int):
        self.total = total
        self.count = 0
        self.start = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def item(self, name: str) -> None:
        self.count += 1
        self._say(f"[{self.count}/{self.total}] {name}")

    def step(self, text: str) -> None:
        self._say(f"    {text}")

    def _say(self, text: str) -> None:
        print(f"{PROG}: {self.elapsed():6.1f} s  {text}", file=sys.stderr, flush=True)


def table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> list[str]:
    """A markdown table (a '|' inside a cell is escaped)."""
    def line(cells) -> str:
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"

    return [line(header), "|" + "---|" * len(header)] + [line(row) for row in rows] + [""]


def pct(ours: float, paper: float) -> float:
    return 100.0 * (ours - paper) / paper


def fmt_pct(value: float) -> str:
    return f"{value:+.2f} %"


def plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def mark(ok: bool | None) -> str:
    return {True: "yes", False: "**no**", None: "–"}[ok]


def si(value: float, unit: str, digits: int = 4) -> str:
    """A value with an SI prefix: si(3.5e-8, 'm') = '35 nm'."""
    k, u = plots.si_scale([value], unit)
    return f"{value * k:.{digits}g} {u}"


# --- spectra helpers -------------------------------------------------------------------------
@dataclass(frozen=True)
class Lines:
    """Named lines of one spectrum: ``levels`` (name → studies.LineLevel), ``visible`` (name →
    bool, see VISIBLE_DB and VISIBLE_RANGE) and ``top``, the largest amplitude up to f_max."""

    levels: dict
    visible: dict
    top: float

    def __getitem__(self, name: str) -> bool:
        return self.visible[name]

    def items(self):
        return self.visible.items()

    def db(self, name: str) -> float:
        """Level of a line in dB re the spectrum's largest amplitude."""
        return 20.0 * math.log10(self.levels[name].amplitude / self.top)

    def describe(self) -> str:
        """The visible lines, each with its dB re the largest unless it is the largest."""
        names = [n for n, ok in self.visible.items() if ok]
        return ", ".join(n if self.db(n) > -0.5 else f"{n} ({self.db(n):.0f} dB)"
                         for n in names) or "none"


def levels(f, a, lines: dict[str, float], f_max: float | None = None) -> Lines:
    """The lines' levels in the spectrum (f, a): tolerance 1.5 bins."""
    df = f[1] - f[0]
    lv = {}
    for name, freq in lines.items():  # the floor band: ±10 bins or ±10 % (decaying lines)
        lv.update(studies.line_levels(f, a, {name: freq}, 1.5 * df, max(10.0 * df, 0.1 * freq)))
    band = (f > 0.0) & (f <= (f_max or f[-1]))
    top = float(a[band].max())
    visible = {n: v.above_floor_db >= VISIBLE_DB and v.amplitude >= VISIBLE_RANGE * top
               for n, v in lv.items()}
    return Lines(lv, visible, top)


def db_ratio(a: float, b: float) -> str:
    return f"{20.0 * math.log10(a / b):.0f} dB" if a > 0.0 and b > 0.0 else "–"


# --- plotting helpers ------------------------------------------------------------------------
def overlay_spectra(ax, curves, name: str, unit: str, lines: dict[str, float], f_max: float):
    """Log-amplitude spectra of several curves [(key, f, a)] in the colours of STYLES, with
    the lines marked (the first curve draws the axes and the line names, see
    plots.plot_spectrum; the colours are explained by the traces' or the orbit's legend)."""
    key0, f0, a0 = curves[0]
    plots.plot_spectrum(ax, f0, a0, name, unit, lines=lines, log_amplitude=True, f_max=f_max)
    ax.lines[0].set(**STYLES[key0])
    band = f0 <= f_max
    k, _ = plots.si_scale(a0[band][1:], unit)
    for key, f, a in curves[1:]:
        keep = f <= f_max
        ax.plot(f[keep], a[keep] * k, **STYLES[key])


def overlay_traces(ax, curves, name: str, unit: str):
    """Several traces [(key, t, x)] minus their means, the means in the title."""
    k, u = plots.si_scale(np.concatenate([x - x.mean() for _, _, x in curves]), unit)
    for key, t, x in curves:
        ax.plot(t, (x - x.mean()) * k, **STYLES[key])
    means = ", ".join(f"{FORMULATION_NAMES[key]} {si(float(x.mean()), unit)}"
                      for key, _, x in curves)
    ax.set_title(f"{name}: means {means}", loc="left", fontsize=8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{name} − mean ({u})")
    ax.set_xlim(curves[0][1][0], curves[0][1][-1])
    ax.grid(True, lw=0.3, alpha=0.5)


def formulation_legend(fig, keys) -> None:
    """One legend for the formulations' colours, below the panels."""
    handles = [plots.plt.Line2D([], [], **STYLES[k], label=FORMULATION_LABELS[k]) for k in keys]
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=9,
               frameon=False)


def element_label(i: int, j: int) -> str:
    return f"K{i + 1}{j + 1}"


def element_unit_of(i: int, j: int) -> str:
    return element_unit("stiffness", DOF_NAMES[i], DOF_NAMES[j])


# --- items -----------------------------------------------------------------------------------
def item_tables(out: str, progress: Progress) -> Section:
    sec = Section("Tables 8–10: natural frequencies of the grinding spindle (Table 6, 100 N "
                  "preload)")
    progress.step("modal analysis at q = 0, 0 and 1000 rpm, both preload equations")
    res = studies.paper_tables(grinding_spindle())
    sec.body += ["Grinding spindle of Table 6 (`config/grinding_spindle.yaml`) at the preload-only "
                 "state q = 0, undamped (M q̈ + G q̇ + K^cg q = 0, Section 3.3.2). Two preload "
                 "equations: *printed* = Eq 23 as printed (axial load Nb·P·sin α_o, "
                 "`model.preload_equation: paper`), *consistent* = Nb·P·sin α_p (the default). "
                 "Errors are relative to the paper; tolerance 0.5 % (printed) and 1.5 % "
                 "(consistent). B/F: backward/forward whirl.", ""]
    rows, worst = [], {"paper": 0.0, "consistent": 0.0}
    for (number, coupling, rpm), paper in TABLES.items():
        k = 0 if rpm == 0.0 else 1
        printed, consistent = res[("paper", coupling)], res[("consistent", coupling)]
        for m, want in enumerate(paper):
            tag = printed.whirl[k][m][:1].upper()
            kind = "axial" if m == 0 else ("bounce" if m < 3 else "rock")
            got_p = printed.frequencies_hz[k, m]
            got_c = consistent.frequencies_hz[k, m]
            worst["paper"] = max(worst["paper"], abs(pct(got_p, want)))
            worst["consistent"] = max(worst["consistent"], abs(pct(got_c, want)))
            rows.append([number, coupling, f"{rpm:g}", f"f{m + 1} {kind} {tag}".rstrip(),
                         f"{want:.3f}", f"{got_p:.3f}", fmt_pct(pct(got_p, want)),
                         f"{got_c:.3f}", fmt_pct(pct(got_c, want))])
    sec.body += table(["Table", "K", "rpm", "mode", "paper (Hz)", "printed (Hz)", "error",
                       "consistent (Hz)", "error"], rows)

    eq68 = res[("paper", "full")].eq68_hz
    sec.body += ["Eq 68 (closed form, zero speed) against Table 8's *Exact* column:", ""]
    sec.body += table(["mode", "paper (Hz)", "Eq 68, printed (Hz)", "error"],
                      [[n, f"{w:.3f}", f"{g:.3f}", fmt_pct(pct(g, w))]
                       for n, w, g in zip(("axial", "bounce", "rock"), TABLE_8_EXACT, eq68)])

    rows = []
    for number, coupling in (("9", "full"), ("10", "diagonal")):
        for kind, m in (("bounce", 1), ("rock", 3)):
            exp = EXPERIMENT_1000_RPM[kind]
            cells = [f"{number} {kind}", f"{exp:.0f}",
                     f"{PAPER_EXPERIMENT_ERRORS[(number, kind)]:+.3f} %"]
            for equation in ("paper", "consistent"):
                got = res[(equation, coupling)].frequencies_hz[1, m]
                cells += [f"{got:.3f}", f"{100.0 * (exp - got) / exp:+.3f} %"]
            rows.append(cells)
    sec.body += ["Against the experiment of Refs [16, 51] at 1000 rpm (the paper's error "
                 "convention: (experimental − model)/experimental, lower mode of each pair):",
                 ""]
    sec.body += table(["", "experiment (Hz)", "paper's error", "printed (Hz)", "error",
                       "consistent (Hz)", "error"], rows)

    rows = []
    for number, coupling, lo, hi in (("9", "full", 1, 2), ("9", "full", 3, 4),
                                     ("10", "diagonal", 3, 4)):
        paper = TABLES[(number, coupling, 1000.0)]
        want = paper[hi] - paper[lo]
        got = res[("paper", coupling)].frequencies_hz[1]
        rows.append([f"{number} {'bounce' if lo == 1 else 'rock'}", f"{want:.3f}",
                     f"{got[hi] - got[lo]:.3f}", fmt_pct(pct(got[hi] - got[lo], want))])
    sec.body += ["Gyroscopic split F − B at 1000 rpm (printed preload equation):", ""]
    sec.body += table(["", "paper (Hz)", "ours (Hz)", "error"], rows)
    sec.check("Tables 8–10, Eq 23 as printed", "20 frequencies (≤ 0.5 %)", f"max error "
              f"{worst['paper']:.2f} %", worst["paper"] <= 0.5)
    sec.check("Tables 8–10, consistent Eq 23", "20 frequencies (≤ 1.5 %)", f"max error "
              f"{worst['consistent']:.2f} %", worst["consistent"] <= 1.5)
    return sec


def item_fig6(out: str, progress: Progress) -> Section:
    sec = Section("Fig 6: load of the Table 3 bearing over one revolution (Section 3.2)")
    cfg = load_config(shipped_config("table3_bearing.yaml"))
    bearing = Rotor(cfg).bearings[0]
    omega = shaft_speed(cfg.speed_rpm)
    progress.step(f"F^b over one revolution at {omega:.0f} rad/s, e_y = -0.061 mm")
    rev = studies.bearing_force_over_revolution(bearing, FIG6_DISPLACEMENT, omega)
    fx = rev.loads[:, 0]
    period = studies.signal_period(fx, rev.t[1] - rev.t[0])
    kin = bearing.frequencies(cfg.speed_rpm)
    sec.body += [f"Bearing `test` of `config/table3_bearing.yaml` (Table 3, Nb = 9, K̄ = "
                 f"{bearing.hertz_constant:.4g} N/m^1.5 from Hertz theory, α_o = "
                 f"{math.degrees(bearing.free_contact_angle):.3f}° from the assumed clearance) "
                 f"held at q^b = [0, −0.061 mm, 0, 0, 0] while the shaft turns once at "
                 f"Ωs = {omega:.1f} rad/s; the cage follows at Ωc/Ωs = {bearing.cage_ratio:.5f}. "
                 f"The period is measured from F_x (squared-difference estimator on "
                 f"{fx.size} samples of the revolution).", ""]
    rows = [["period of F_x (s)", f"{FIG6_PERIOD:.5f}", f"{period:.6f}",
             fmt_pct(pct(period, FIG6_PERIOD))],
            ["1/period (Hz)", f"{FIG6_FREQUENCY:.3f}", f"{1.0 / period:.3f}",
             fmt_pct(pct(1.0 / period, FIG6_FREQUENCY))],
            ["f_o = Nb f_c (Hz)", f"{FIG6_F_O:.3f}", f"{kin.bpfo:.3f}",
             fmt_pct(pct(kin.bpfo, FIG6_F_O))],
            ["f_c (Hz)", f"{FIG6_F_C:.3f}", f"{kin.cage:.3f}", fmt_pct(pct(kin.cage, FIG6_F_C))],
            ["period × f_o (ours)", "1", f"{period * kin.bpfo:.5f}",
             fmt_pct(100.0 * (period * kin.bpfo - 1.0))],
            ["F_x peak to valley (N)", "figure only", f"{np.ptp(fx):.1f}", ""],
            ["F_y mean (N)", "not given", f"{rev.loads[:, 1].mean():.1f}", ""]]
    sec.body += table(["quantity", "paper", "ours", "error"], rows)
    sec.body += ["The paper reads 0.00433 s off its plot and quotes 230.947 Hz for it; "
                 "1/0.00433 s is 230.9 Hz. F_x is periodic at f_o with visible harmonic "
                 "distortion, as the paper describes; its amplitude cannot be compared (the "
                 "paper gives the curve only).", "", "![Fig 6](fig6.png)", ""]
    sec.check("Fig 6 period of F_x", f"{FIG6_PERIOD} s ≈ 1/f_o (±3 %)", f"{period:.6f} s "
              f"({fmt_pct(pct(period, FIG6_PERIOD))})", abs(pct(period, FIG6_PERIOD)) <= 3.0)

    fig, (ax, ay) = plots.plt.subplots(2, 1, figsize=(10.0, 6.0), sharex=True,
                                       height_ratios=[2.0, 1.0], layout="constrained")
    deg = np.degrees(rev.shaft_angle)
    ax.plot(deg, fx, color="tab:red", lw=1.2, label="$F_x^b$ (this package)")
    peaks = np.flatnonzero((fx[1:-1] > fx[:-2]) & (fx[1:-1] >= fx[2:])) + 1
    for p in peaks:
        ax.axvline(deg[p], color="0.5", lw=0.6, ls=":")
    ax.set_ylabel("$F_x^b$ (N)")
    ax.set_title(f"Table 3 bearing, $e_y$ = −0.061 mm, Ωs = {omega:.0f} rad/s: period "
                 f"{period * 1e3:.4f} ms = 1/{1.0 / period:.2f} Hz (paper 4.33 ms); "
                 f"$f_o$ = {kin.bpfo:.2f} Hz", fontsize=9)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=8, loc="lower right")
    ay.plot(deg, rev.loads[:, 1], color="0.2", lw=1.0)
    ay.set_ylabel("$F_y^b$ (N)")
    ay.set_xlabel("shaft rotation (deg)")
    ay.set_xlim(0.0, 360.0)
    ay.set_xticks(np.arange(0, 361, 45))
    ay.grid(True, lw=0.3, alpha=0.5)
    top = ax.secondary_xaxis("top", functions=(lambda d: np.radians(d) / omega * 1e3,
                                               lambda ms: np.degrees(ms * 1e-3 * omega)))
    top.set_xlabel("time (ms)")
    plots.save(fig, os.path.join(out, "fig6.png"))
    return sec


def item_fig7(out: str, progress: Progress) -> Section:
    sec = Section("Fig 7 / Table 5: unbalanced rotor on SKF 6002 bearings (Section 3.3.1)")
    cfg = load_config(shipped_config("skf6002_rotor.yaml"))
    sim = Simulator(cfg)
    rate = sim.sample_rate
    progress.step(f"simulating {FIG7_SETTLE + FIG7_RECORD:g} s of the SKF 6002 rotor")
    sim.run(int(FIG7_SETTLE * rate))
    s = sim.run(int(FIG7_RECORD * rate))
    y = s.q[:, 1]
    f, a = amplitude_spectrum(y, rate)
    kin = Rotor(cfg).bearings[0].frequencies(cfg.speed_rpm)
    all_lines = characteristic_lines(kin.shaft, None, kin.bpfo, harmonics=4, sidebands=3)
    lines = {n: all_lines[n] for n in TABLE_5}
    paper_lines = characteristic_lines(FIG7_F_S, None, FIG7_F_O, harmonics=3, sidebands=3)
    found = levels(f, a, lines, 300.0)
    lv, visible = found.levels, found.visible
    peaks = label_peaks(find_peaks(f, a, max_peaks=12, f_max=250.0), all_lines,
                        1.5 * (f[1] - f[0]))
    dominant = peaks[0]
    sec.body += [f"`config/skf6002_rotor.yaml` (Table 4): {cfg.speed_rpm:g} rpm, W = 6 N, "
                 "unbalance 0.15 W, C_v = 200 N·s/m per ball contact, 3 µm radial clearance, "
                 "nonlinear ball forces with cage rotation, RK4 at "
                 f"{rate:g} Hz × {cfg.simulation.steps_per_sample}. Spectrum of the mass-centre "
                 f"vertical displacement y over {FIG7_RECORD:g} s after {FIG7_SETTLE:g} s "
                 f"(zero mean, Hann window; resolution {f[1] - f[0]:.3g} Hz). A line is "
                 f"*visible* if it stands ≥ {VISIBLE_DB:g} dB above the median of the spectrum "
                 "within ±10 bins or ±10 % of its frequency, whichever is wider, and within "
                 f"{-20 * math.log10(VISIBLE_RANGE):.0f} dB of the largest peak.", ""]
    rows = []
    for name, (in_paper, in_tiwari) in TABLE_5.items():
        v = lv[name]
        rows.append([name, f"{paper_lines[name]:.3f}", f"{v.frequency_hz:.3f}",
                     si(v.amplitude, "m"), f"{v.above_floor_db:.1f}", mark(visible[name]),
                     mark(in_paper), mark(in_tiwari)])
    sec.body += table(["line", "paper (Hz)", "ours (Hz)", "amplitude", "dB re floor",
                       "visible", "paper Fig 7", "Tiwari Fig 19"], rows)
    amp_err = pct(dominant.amplitude, FIG7_AMPLITUDE)
    sec.body += [f"Dominant line: {dominant.label or '?'} at {dominant.frequency_hz:.3f} Hz, "
                 f"{si(dominant.amplitude, 'm')}; paper 0.035 µm ({fmt_pct(amp_err)}), "
                 f"Tiwari ≈ 0.0325 µm ({fmt_pct(pct(dominant.amplitude, FIG7_TIWARI_AMPLITUDE))}). "
                 f"f_o differs by {fmt_pct(pct(kin.bpfo, FIG7_F_O))}: the configuration's free "
                 "contact angle from the clearance (10.18°) enters Eq 20, Table 5 uses "
                 "Ωc = Ωs R_i/(R_i + R_o) (α = 0). The response is not periodic: f_s stands "
                 f"{lv['f_s'].above_floor_db:.0f} dB above a broadband floor that carries "
                 "further combination tones (2f_o ± n f_s, ...). The amplitude depends on "
                 "assumptions of the "
                 "configuration that Table 4 does not fix (two bearings sharing W, per-ball "
                 "damping C_v, groove radii, inertias) and on the strongly nonlinear contact: "
                 f"x moves {si(np.ptp(s.q[:, 0]), 'm')} peak to valley, y "
                 f"{si(np.ptp(y), 'm')}, against the 3 µm clearance.", "",
                 "![Fig 7](fig7.png)", ""]
    missing = [n for n, (p, _) in TABLE_5.items() if p and not visible[n]]
    sec.check("Fig 7 dominant line", "f_s, 0.035 µm (±20 %)", f"{dominant.label}, "
              f"{si(dominant.amplitude, 'm')} ({fmt_pct(amp_err)})",
              dominant.label == "f_s" and abs(amp_err) <= 20.0)
    sec.check("Table 5 lines visible", "all 9", f"{9 - len(missing)} of 9"
              + (f" (not: {', '.join(missing)})" if missing else ""), not missing)

    title = (f"SKF 6002 rotor, {cfg.speed_rpm:g} rpm: mass-centre vertical displacement y "
             f"(trace: 0.3 s); spectrum of {FIG7_RECORD:g} s after {FIG7_SETTLE:g} s, Hann, "
             f"resolution {f[1] - f[0]:.3g} Hz (paper Fig 7: f_s dominant, 0.035 µm)")
    w = s.t <= s.t[0] + 0.3
    fig = plots.analysis_figure(s.t[w], y[w], f, a, name="y", unit="m", title=title,
                                lines=lines, peaks=peaks, f_max=250.0)
    plots.save(fig, os.path.join(out, "fig7.png"))
    return sec


FIG8_PRELOADS = np.concatenate([np.arange(10.0, 100.0, 5.0), np.arange(100.0, 701.0, 20.0)])
FIG8_TABLE_PRELOADS = (10.0, 50.0, 100.0, 200.0, 400.0, 700.0)


def item_fig8(out: str, progress: Progress) -> Section:
    sec = Section("Fig 8: natural frequencies vs bearing axial preload, full vs diagonal")
    cfg = studies.set_bearings(grinding_spindle(), damping=0.0).with_parameters(
        **{"model.preload_equation": "paper"})
    progress.step(f"preload sweep, {FIG8_PRELOADS.size} preloads × 2 speeds × 2 couplings")
    sweeps = {c: studies.preload_sweep(cfg, FIG8_PRELOADS, (0.0, 1000.0), coupling=c)
              for c in ("full", "diagonal")}
    full, diag = sweeps["full"], sweeps["diagonal"]
    sec.body += ["Grinding spindle (Table 6) with the preload P on both bearings, q = 0, "
                 "Eq 23 as printed, undamped (as Tables 8–10), 0 and 1000 rpm. Bounce and rock "
                 "are the mean of each B/F pair (the split is below 1.5 Hz). Paper values exist "
                 "only at "
                 "100 N (Tables 8–10, see *tables*); the paper states the trends checked below.",
                 ""]
    rows = []
    idx = [int(np.argmin(np.abs(FIG8_PRELOADS - p))) for p in FIG8_TABLE_PRELOADS]
    for i in idx:
        fb, db = full.bounce_hz[i, 0].mean(), diag.bounce_hz[i, 0].mean()
        fr, dr = full.rock_hz[i, 0].mean(), diag.rock_hz[i, 0].mean()
        rows.append([f"{FIG8_PRELOADS[i]:g}", f"{full.axial_hz[i, 0]:.1f}",
                     f"{diag.axial_hz[i, 0]:.1f}", f"{fb:.1f}", f"{db:.1f}",
                     f"{db - fb:+.1f}", f"{fr:.1f}", f"{dr:.1f}", f"{dr - fr:+.1f}"])
    sec.body += ["At 0 rpm (Hz):", ""]
    sec.body += table(["P (N)", "axial full", "axial diag", "bounce full", "bounce diag",
                       "Δ bounce", "rock full", "rock diag", "Δ rock"], rows)
    d_bounce = diag.bounce_hz.mean(axis=2) - full.bounce_hz.mean(axis=2)
    d_rock = diag.rock_hz.mean(axis=2) - full.rock_hz.mean(axis=2)
    d_axial = np.max(np.abs(diag.axial_hz - full.axial_hz) / full.axial_hz)
    gyro = np.max(np.abs(full.axial_hz[:, 1] - full.axial_hz[:, 0]))
    rel_bounce = d_bounce / full.bounce_hz.mean(axis=2)
    rel_rock = -d_rock / full.rock_hz.mean(axis=2)
    growing = bool(np.all(np.diff(np.abs(d_bounce[:, 0])) > 0)
                   and np.all(np.diff(np.abs(d_rock[:, 0])) > 0))
    slopes = np.diff(full.bounce_hz[:, 0].mean(axis=1)) / np.diff(FIG8_PRELOADS)
    rows = [["diagonal raises bounce (all P, 0 and 1000 rpm)", "yes",
             f"Δ {d_bounce.min():+.1f} … {d_bounce.max():+.1f} Hz",
             mark(bool(np.all(d_bounce > 0)))],
            ["diagonal lowers rock", "yes", f"Δ {d_rock.max():+.1f} … {d_rock.min():+.1f} Hz",
             mark(bool(np.all(d_rock < 0)))],
            ["axial unchanged by coupling", "yes", f"max relative change {d_axial:.1e}",
             mark(d_axial < 1e-9)],
            ["axial unchanged by speed", "yes", f"max change {gyro:.1e} Hz", mark(gyro < 1e-6)],
            ["|Δ| grows with preload", "yes", f"|Δ bounce| {abs(d_bounce[0, 0]):.1f} → "
             f"{abs(d_bounce[-1, 0]):.1f} Hz, |Δ rock| {abs(d_rock[0, 0]):.1f} → "
             f"{abs(d_rock[-1, 0]):.1f} Hz", mark(growing)],
            ["bounce most affected (relative)", "yes", f"bounce {100 * rel_bounce.max():.1f} %, "
             f"rock {100 * rel_rock.max():.1f} %", mark(bool(rel_bounce.min() > rel_rock.max()))],
            ["frequencies rise, faster at low preload", "yes",
             f"d(bounce)/dP {slopes[0]:.2f} → {slopes[-1]:.3f} Hz/N",
             mark(bool(np.all(slopes > 0) and slopes[-1] < slopes[0]))]]
    sec.body += ["The paper's statements (Section 3.4.1, Conclusion 3):", ""]
    sec.body += table(["statement", "paper", "ours", "agrees"], rows)
    sec.body += ["![Fig 8](fig8.png)", ""]
    held = sum(r[3] == "yes" for r in rows)
    sec.check("Fig 8 trends", plural(len(rows), "statement"), f"{held} of {len(rows)} hold",
              held == len(rows))

    fig, axes = plots.plt.subplots(1, 3, figsize=(14.0, 4.6), layout="constrained")
    for ax, what, title in zip(axes, ("axial_hz", "bounce_hz", "rock_hz"),
                               ("(a) axial", "(b) bounce", "(c) rock / pitch")):
        for coupling, ls in (("full", "-"), ("diagonal", "--")):
            data = getattr(sweeps[coupling], what)
            for j, (rpm, colour) in enumerate(((0.0, "0.1"), (1000.0, "tab:red"))):
                values = data[:, j] if data.ndim == 2 else data[:, j].mean(axis=1)
                ax.plot(FIG8_PRELOADS, values, ls=ls, color=colour, lw=1.1 if j == 0 else 0.9,
                        label=f"{coupling}, {rpm:g} rpm")
        for (number, coupling, rpm), paper in TABLES.items():
            value = {"axial_hz": paper[0], "bounce_hz": np.mean(paper[1:3]),
                     "rock_hz": np.mean(paper[3:5])}[what]
            ax.plot(100.0, value, "o" if coupling == "full" else "s", mfc="none", ms=7,
                    color="tab:green", label=f"paper, Table {number}" if rpm == 0.0 else None)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("bearing axial preload (N)")
        ax.set_ylabel("natural frequency (Hz)")
        ax.grid(True, lw=0.3, alpha=0.5)
    axes[0].legend(fontsize=8, loc="lower right")
    fig.suptitle("Grinding spindle (Table 6), q = 0, Eq 23 as printed: full $K^{cg}$ (solid) vs "
                 "diagonal $K^{cg}_{inc}$ (dashed), 0 rpm (black) and 1000 rpm (red, mean of the "
                 "B/F pair; it covers the 0 rpm curve: the gyroscopic shift is below 1 Hz)",
                 fontsize=10)
    plots.save(fig, os.path.join(out, "fig8.png"))
    return sec


def _response_lines(cfg: SpindleConfig) -> dict[str, float]:
    kin = Rotor(cfg).bearings[0].frequencies(cfg.speed_rpm)
    return characteristic_lines(kin.shaft, None, kin.bpfo, harmonics=4, sidebands=1)


def item_figs9_11(out: str, progress: Progress) -> Section:
    sec = Section("Figs 9–11: time-varying vs standard vs diagonal stiffness (Section 3.4.2)")
    sec.body += [f"Grinding spindle (Table 6) at {RESPONSE_RPM:g} rpm, preload "
                 f"{RESPONSE_PRELOAD:g} N, C_v = {RESPONSE_DAMPING:g} N·s/m, μa = μb = 18 µm, "
                 f"gravity (54 N) and {BELT_FORCE:g} N at {BELT_ANGLE_DEG}° to +X_s (towards +Y_s) "
                 "at the mass centre, Nb = 5 and 16. Formulations (`model.studies.FORMULATIONS`): "
                 "*time-varying* = nonlinear ball forces with the cage turning (K^cg), "
                 "*standard* = the same with the balls frozen (K_std), *diagonal* = the "
                 "quasi-linear Eq 67 with K_inc, D_inc. Each run starts at rest in its model's "
                 f"static equilibrium; {SETTLE:g} s are dropped, {RECORD:g} s analysed (resolution "
                 f"{1.0 / RECORD:g} Hz); K^cg is the full matrix of Eq 54 at the simulated state "
                 f"({MATRIX_RATE:g} Hz), also along the diagonal run (Fig 11). *Visible* as in "
                 "Fig 7. Amplitudes are single-sided (Hann).", ""]
    ratio = {}
    for nb in (5, 16):
        cfg = response_config(nb, belt=True)
        runs = {}
        for form in studies.FORMULATIONS:
            progress.step(f"Nb = {nb}: {FORMULATION_NAMES[form]}, {SETTLE + RECORD:g} s")
            runs[form] = studies.time_varying_stiffness(cfg, RECORD, formulation=form,
                                                        settle=SETTLE, matrix_rate=MATRIX_RATE)
        lines = _response_lines(cfg)
        f_max = 1.15 * lines["4f_o"]
        rows, found = [], {}
        signals = [("y", None)] + list(K_ELEMENTS)
        for key in signals:
            for form, r in runs.items():
                if key == ("y", None):
                    name, unit, x, rate = "y", "m", r.q[:, 1], r.sample_rate
                else:
                    i, j = key
                    name, unit = element_label(i, j), element_unit_of(i, j)
                    x, rate = r.stiffness[:, i, j], r.matrix_rate
                f, a = amplitude_spectrum(x, rate)
                found[(name, form)] = (f, a, levels(f, a, lines, f_max))
                lv = found[(name, form)][2].levels
                rows.append([name, FORMULATION_NAMES[form], si(x.mean(), unit),
                             si(np.ptp(x), unit), si(lv["f_s"].amplitude, unit),
                             db_ratio(lv["f_o"].amplitude, lv["f_s"].amplitude),
                             db_ratio(lv["2f_o"].amplitude, lv["f_s"].amplitude),
                             found[(name, form)][2].describe()])
        k35 = {form: found[("K35", form)][2].levels["f_o"].amplitude for form in runs}
        ratio[nb] = k35["diagonal"] / k35["time_varying"]
        sec.body += [f"### Nb = {nb}: f_s = {lines['f_s']:.3f} Hz, f_o = {lines['f_o']:.3f} Hz",
                     ""]
        sec.body += table(["signal", "formulation", "mean", "peak to valley", "A(f_s)",
                           "A(f_o) re A(f_s)", "A(2f_o) re A(f_s)",
                           "visible lines (dB re the largest)"], rows)
        orbit = {form: np.hypot(np.ptp(r.q[:, 0]), np.ptp(r.q[:, 1])) for form, r in runs.items()}
        _response_checks(sec, nb, runs, found, orbit, ratio[nb])
        sec.body += [f"![Fig 9, Nb = {nb}](fig9_nb{nb}.png)", "",
                     f"![Fig 10, Nb = {nb}](fig10_nb{nb}.png)", "",
                     f"![Fig 11, Nb = {nb}](fig11_nb{nb}.png)", ""]
        progress.step(f"Nb = {nb}: figures")
        _plot_fig9(out, nb, runs, found, lines, f_max)
        _plot_fig10(out, nb, runs, found, lines, f_max)
        _plot_fig11(out, nb, runs, found, lines, f_max)
    sec.body += ["Notes: the *time-varying* and *standard* runs use the nonlinear ball forces "
                 "(the configured contact model). The quasi-linear Eq 67 with the full K^cg is "
                 "not used: on this case K^cg(q) q = F has no rest state that the fixed-point "
                 "iteration finds, and started from the nonlinear equilibrium it leaves the "
                 "contact region within 10 ms (z ≈ −0.2 mm), where K^cg vanishes and nothing "
                 "restores it. The diagonal run starts at rest in its own (K_inc) equilibrium, "
                 "where x, y are uncoupled from the tilts, so its K^cg means differ from the "
                 "full runs'.", ""]
    return sec


def _response_checks(sec, nb, runs, found, orbit, ratio):
    """The paper's statements on Figs 9-11 for one ball count, as a table and summary."""
    def vis(name, form="time_varying") -> Lines:
        return found[(name, form)][2]

    def ptp(i, j, form):
        return float(np.ptp(runs[form].stiffness[:, i, j]))

    def no_cage_lines(v: Lines) -> bool:
        return not any(ok for n, ok in v.items() if "f_o" in n)

    rows = []
    if nb == 5:
        tv, std = vis("y"), vis("y", "standard")
        rows.append(["Fig 9b: y, time-varying has f_s, f_o, 2f_o", "yes", tv.describe(),
                     mark(tv["f_s"] and tv["f_o"] and tv["2f_o"])])
        rows.append(["Fig 9b: y, standard has f_s only", "yes", std.describe(),
                     mark(std["f_s"] and no_cage_lines(std))])
        rows.append(["Fig 9a: orbit of time-varying larger than standard", "yes",
                     f"{si(orbit['time_varying'], 'm')} vs {si(orbit['standard'], 'm')} "
                     "(diagonal of the x–y peak-to-valley box)",
                     mark(orbit["time_varying"] > orbit["standard"])])
        k44 = vis("K44")
        rows.append(["Fig 10c: K44 has f_s, n f_o (n = 1–4)", "yes", k44.describe(),
                     mark(all(k44[n] for n in ("f_s", "f_o", "2f_o", "3f_o", "4f_o")))])
        k35 = vis("K35")
        rows.append(["Fig 10f: K35 has f_s, f_o, 2f_o", "yes", k35.describe(),
                     mark(k35["f_s"] and k35["f_o"] and k35["2f_o"])])
        rows.append(["Fig 11: K35 f_o amplitude, diagonal / time-varying",
                     f"{FIG11_RATIO} (±25 %)",
                     f"{ratio:.3f}", mark(abs(ratio - FIG11_RATIO) <= 0.25 * FIG11_RATIO)])
    else:
        k35 = vis("K35")
        rows.append(["Fig 10h: K35 has f_s and f_o", "yes", k35.describe(),
                     mark(k35["f_s"] and k35["f_o"])])
        k45 = vis("K45")
        rows.append(["Fig 10i: K45 has f_s, f_o, f_o ± f_s", "yes", k45.describe(),
                     mark(k45["f_s"] and k45["f_o"] and k45["f_o-f_s"] and k45["f_o+f_s"])])
    off = [(i, j) for i, j in K_ELEMENTS if i != j]
    ratios = [ptp(i, j, "time_varying") / max(ptp(i, j, "standard"), 1e-300) for i, j in off]
    rows.append(["off-diagonal peak to valley: time-varying ≫ standard", "yes",
                 ", ".join(f"{element_label(i, j)} ×{r:.3g}" for (i, j), r in zip(off, ratios)),
                 mark(min(ratios) > 3.0)])
    std_only = all(no_cage_lines(vis(element_label(i, j), "standard")) for i, j in K_ELEMENTS)
    rows.append(["standard K^cg: lines at n f_s only (period 1/f_s)", "yes",
                 "yes" if std_only else "no", mark(std_only)])
    sec.body += [f"The paper's statements for Nb = {nb}:", ""]
    sec.body += table(["statement", "paper", "ours", "agrees"], rows)
    held = sum(r[3] == "yes" for r in rows)
    sec.check(f"Figs 9–11, Nb = {nb}", plural(len(rows), "statement"),
              f"{held} of {len(rows)} hold", held == len(rows))


def _plot_fig9(out, nb, runs, found, lines, f_max):
    fig = plots.plt.figure(figsize=(14.0, 5.6), layout="constrained")
    grid = fig.add_gridspec(1, 2, width_ratios=[1.0, 2.0])
    ax = fig.add_subplot(grid[0, 0])
    window = {form: r.t <= r.t[0] + 2.0 for form, r in runs.items()}
    both = np.concatenate([np.concatenate([r.q[window[form], 0] - r.q[:, 0].mean(),
                                           r.q[window[form], 1] - r.q[:, 1].mean()])
                           for form, r in runs.items()])
    k, u = plots.si_scale(both, "m")
    for form, r in runs.items():
        w = window[form]
        ax.plot((r.q[w, 0] - r.q[:, 0].mean()) * k, (r.q[w, 1] - r.q[:, 1].mean()) * k,
                **STYLES[form], label=FORMULATION_LABELS[form])
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"x − mean ({u})")
    ax.set_ylabel(f"y − mean ({u})")
    ax.set_title("(a) mass-centre orbit, 2 s (10 revolutions)", fontsize=9)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=7, loc="upper right")
    overlay_spectra(fig.add_subplot(grid[0, 1]),
                    [(form, *found[("y", form)][:2]) for form in runs], "y", "m", lines, f_max)
    fig.suptitle(f"Fig 9, Nb = {nb}: {RESPONSE_RPM:g} rpm, preload {RESPONSE_PRELOAD:g} N, "
                 f"gravity + {BELT_FORCE:g} N at {BELT_ANGLE_DEG}°, μ = 18 µm; (a) orbit, "
                 f"(b) spectrum of y ({RECORD:g} s, Hann)", fontsize=10)
    plots.save(fig, os.path.join(out, f"fig9_nb{nb}.png"))


def _plot_fig10(out, nb, runs, found, lines, f_max):
    fig, axes = plots.plt.subplots(len(K_ELEMENTS), 2, figsize=(15.0, 3.0 * len(K_ELEMENTS)),
                                   width_ratios=[1.0, 1.3], layout="constrained")
    for row, (i, j) in enumerate(K_ELEMENTS):
        unit = element_unit_of(i, j)
        name = element_label(i, j)
        traces = []
        for form, r in runs.items():
            w = r.matrix_t <= r.matrix_t[0] + TRACE
            traces.append((form, r.matrix_t[w], r.stiffness[w, i, j]))
        overlay_traces(axes[row, 0], traces, name, unit)
        overlay_spectra(axes[row, 1], [(form, *found[(name, form)][:2]) for form in runs],
                        name, unit, lines, f_max)
    fig.suptitle(f"Fig 10, Nb = {nb}: elements of the full $K^{{cg}}$ (Eq 54) along each "
                 f"response: time ({TRACE:g} s) and spectrum ({RECORD:g} s)", fontsize=11)
    formulation_legend(fig, runs)
    plots.save(fig, os.path.join(out, f"fig10_nb{nb}.png"))


def _plot_fig11(out, nb, runs, found, lines, f_max):
    fig, axes = plots.plt.subplots(1, 2, figsize=(15.0, 3.8), width_ratios=[1.0, 1.3],
                                   layout="constrained")
    forms = ("time_varying", "diagonal")
    traces = []
    for form in forms:
        r = runs[form]
        w = r.matrix_t <= r.matrix_t[0] + TRACE
        traces.append((form, r.matrix_t[w], r.stiffness[w, 2, 4]))
    overlay_traces(axes[0], traces, "K35", element_unit_of(2, 4))
    overlay_spectra(axes[1], [(form, *found[("K35", form)][:2]) for form in forms], "K35",
                    element_unit_of(2, 4), lines, f_max)
    fig.suptitle(f"Fig 11, Nb = {nb}: $K_{{35}}^{{cg}}$ along the diagonal-stiffness response "
                 "vs the time-varying one", fontsize=10)
    formulation_legend(fig, forms)
    plots.save(fig, os.path.join(out, f"fig11_nb{nb}.png"))


def item_figs12_13(out: str, progress: Progress) -> Section:
    nose = grinding_spindle().rotor.cutting_nose_position
    sec = Section("Figs 12–13: 50 N horizontal force at the cutting nose (Section 3.4.2)")
    sec.body += [f"As Figs 9–11 without the 203 N force; instead {CUTTING_FORCE[0]:g} N along "
                 f"+X_s at the cutting nose, station L = {nose:g} m from the mass centre "
                 "(`rotor.cutting_nose_position` of `config/grinding_spindle.yaml`: ASSUMED half "
                 "the 0.421 m shaft length; the paper gives no station). Time-varying "
                 "formulation. The force steps on at t = 0 from the gravity equilibrium, so the "
                 "spectrum of the axial acceleration z̈ covers t = 0 … "
                 f"{SETTLE + RECORD:g} s and shows the axial free vibration this excites; K35 "
                 f"is analysed from {SETTLE:g} s. f^a (ours) is the axial natural frequency of "
                 "the modal analysis at the loaded equilibrium (line f_n1 in the figures). "
                 "*Visible* as in Fig 7.", ""]
    for nb, number in ((5, 12), (16, 13)):
        cfg = response_config(nb, belt=False)
        progress.step(f"Nb = {nb}: {SETTLE + RECORD:g} s with the cutting force")
        r = studies.time_varying_stiffness(cfg, SETTLE + RECORD, wrench=CUTTING_FORCE,
                                           matrix_rate=MATRIX_RATE)
        f_axial = float(studies.loaded_modes(cfg, CUTTING_FORCE).frequencies_hz[0])
        f_axial0 = float(modal_analysis(Rotor(cfg), 0.0).frequencies_hz[0])
        k_lines = _response_lines(cfg)
        z_lines = {n: k_lines[n] for n in ("f_s", "f_o", "2f_o")} | {"f_n1": f_axial}
        fz, az = amplitude_spectrum(r.qdd[:, 2], r.sample_rate)
        z_max = 1.4 * f_axial
        z_found = levels(fz, az, z_lines, z_max)
        axial_peak = find_peaks(fz, az, f_min=0.8 * f_axial, f_max=1.2 * f_axial,
                                max_peaks=1)[0]
        keep = r.matrix_t >= SETTLE
        k35 = r.stiffness[keep, 2, 4]
        fk, ak = amplitude_spectrum(k35, r.matrix_rate)
        k_max = 1.15 * k_lines["4f_o"]
        k_found = levels(fk, ak, k_lines, k_max)
        k_dominant = max(k_found.levels, key=lambda n: k_found.levels[n].amplitude)
        no_cage = not any(ok for n, ok in k_found.items() if "f_o" in n)
        sec.body += [f"### Fig {number}: Nb = {nb} (f_s = {k_lines['f_s']:.3f} Hz, f_o = "
                     f"{k_lines['f_o']:.3f} Hz)", ""]
        rows = [["K35 mean, peak to valley", "figure only",
                 f"{si(k35.mean(), 'N/rad')}, {si(np.ptp(k35), 'N/rad')}", ""],
                ["K35 lines", "f_s (dominant), f_o" if nb == 5 else "f_s only",
                 f"{k_found.describe()}; dominant {k_dominant}",
                 mark(k_dominant == "f_s" and k_found["f_o"] if nb == 5
                      else k_found["f_s"] and no_cage)]]
        if nb == 5:
            rows += [["z̈ lines", "f_s, f_o, 2f_o, f^a", z_found.describe(),
                      mark(all(z_found[n] for n in z_lines))],
                     ["f^a, modal at the loaded equilibrium (Hz)", f"{FIG12_AXIAL} (±2 %)",
                      f"{f_axial:.2f} ({fmt_pct(pct(f_axial, FIG12_AXIAL))})",
                      mark(abs(pct(f_axial, FIG12_AXIAL)) <= 2.0)],
                     ["f^a, peak of the z̈ spectrum (Hz)", f"{FIG12_AXIAL} (±2 %)",
                      f"{axial_peak.frequency_hz:.2f} "
                      f"({fmt_pct(pct(axial_peak.frequency_hz, FIG12_AXIAL))})",
                      mark(abs(pct(axial_peak.frequency_hz, FIG12_AXIAL)) <= 2.0)],
                     ["f^a at q = 0, 0 rpm (Hz)", "", f"{f_axial0:.2f} "
                      f"({fmt_pct(pct(f_axial0, FIG12_AXIAL))})", ""]]
        else:
            rows += [["z̈ lines", "not shown", z_found.describe(), ""],
                     ["f^a, modal at the loaded equilibrium (Hz)", "not given",
                      f"{f_axial:.2f}", ""]]
        amps = ", ".join(f"{n} {si(z_found.levels[n].amplitude, 'm/s²')} "
                         f"({z_found.levels[n].above_floor_db:.0f} dB re floor, "
                         f"{z_found.db(n):.0f} dB re the largest)" for n in z_lines)
        sec.body += table(["quantity", "paper", "ours", "agrees"], rows)
        sec.body += [f"z̈ lines: {amps}.", "", f"![Fig {number}](fig{number}_nb{nb}.png)", ""]
        checked = [row for row in rows if row[3]]
        held = sum(row[3] == "yes" for row in checked)
        sec.check(f"Fig {number}, Nb = {nb}", plural(len(checked), "statement"),
                  f"{held} of {len(checked)} hold", held == len(checked))
        _plot_fig12(out, number, nb, r, keep, (fk, ak), k_lines, k_max, (fz, az), z_lines,
                    z_max, f_axial)
    return sec


def _plot_fig12(out, number, nb, r, keep, k_spec, k_lines, k_max, z_spec, z_lines, z_max,
                f_axial):
    fig, axes = plots.plt.subplots(2, 2, figsize=(15.0, 7.8), width_ratios=[1.0, 1.3],
                                   layout="constrained")
    t = r.matrix_t[keep]
    w = t <= t[0] + TRACE
    plots.plot_trace(axes[0, 0], t[w], r.stiffness[keep, 2, 4][w], "K35", "N/rad")
    plots.plot_spectrum(axes[0, 1], *k_spec, "K35", "N/rad", lines=k_lines, log_amplitude=True,
                        f_max=k_max)
    w = r.t <= 0.25
    plots.plot_trace(axes[1, 0], r.t[w], r.qdd[w, 2], "z̈", "m/s²")
    axes[1, 0].set_title(axes[1, 0].get_title(loc="left") + " (first 0.25 s; the force steps "
                         "on at t = 0)", loc="left", fontsize=8)
    plots.plot_spectrum(axes[1, 1], *z_spec, "z̈", "m/s²", lines=z_lines, log_amplitude=True,
                        f_max=z_max)
    fig.suptitle(f"Fig {number}, Nb = {nb}: {CUTTING_FORCE[0]:g} N along +$X_s$ at the cutting "
                 f"nose, {RESPONSE_RPM:g} rpm, preload {RESPONSE_PRELOAD:g} N, μ = 18 µm, "
                 "time-varying $K^{cg}$\n"
                 f"top: $K_{{35}}^{{cg}}$, spectrum of {RECORD:g} s from t = {SETTLE:g} s; "
                 f"bottom: axial acceleration z̈, spectrum of t = 0 … {r.t[-1]:.0f} s; "
                 f"$f_{{n1}}$ = axial natural frequency {f_axial:.2f} Hz (paper $f^a$ = "
                 f"{FIG12_AXIAL} Hz)", fontsize=10)
    plots.save(fig, os.path.join(out, f"fig{number}_nb{nb}.png"))


CAMPBELL_SPEEDS = np.linspace(0.0, 30000.0, 121)
CAMPBELL_TABLE_SPEEDS = (0.0, 1000.0, 10000.0, 20000.0, 30000.0)


def item_campbell(out: str, progress: Progress) -> Section:
    sec = Section("Campbell diagram of the default spindle")
    cfg = grinding_spindle()
    progress.step(f"modal analysis at {CAMPBELL_SPEEDS.size} speeds, 0–30 000 rpm")
    cd = studies.campbell_diagram(cfg, CAMPBELL_SPEEDS)
    kin = Rotor(cfg).bearings[0].frequencies(1.0)
    f_s, f_o = CAMPBELL_SPEEDS / 60.0, CAMPBELL_SPEEDS * kin.bpfo
    sec.body += ["The embedded default (`config/grinding_spindle.yaml`: Table 6, 100 N preload, "
                 "consistent Eq 23, full coupling) about its static equilibrium under gravity. "
                 "Modes are sorted by frequency at each speed; A axial, B backward, F forward "
                 "whirl. The only paper values at speed are the experiment's 1050 Hz (bounce) "
                 "and 1590 Hz (rock) at 1000 rpm (Refs [16, 51]).", ""]
    rows = []
    for rpm in CAMPBELL_TABLE_SPEEDS:
        k = int(np.argmin(np.abs(CAMPBELL_SPEEDS - rpm)))
        tags = ["A" if kind == "axial" else {"forward": "F", "backward": "B"}.get(w, "")
                for kind, w in zip(cd.kinds[k], cd.whirl[k])]
        rows.append([f"{rpm:g}"] + [f"{f:.1f} {t}" for f, t in zip(cd.frequencies_hz[k], tags)])
    sec.body += table(["rpm", "mode 1", "mode 2", "mode 3", "mode 4", "mode 5"], rows)
    k = int(np.argmin(np.abs(CAMPBELL_SPEEDS - 1000.0)))
    lateral = np.sort(cd.frequencies_hz[k][cd.kinds[k] != "axial"])
    rows = [[kind, f"{exp:.0f}", f"{got:.1f}", f"{100.0 * (exp - got) / exp:+.2f} %"]
            for kind, exp, got in (("bounce B", EXPERIMENT_1000_RPM["bounce"], lateral[0]),
                                   ("rock B", EXPERIMENT_1000_RPM["rock"], lateral[2]))]
    sec.body += ["At 1000 rpm against the experiment ((experimental − model)/experimental):", ""]
    sec.body += table(["mode", "experiment (Hz)", "ours (Hz)", "error"], rows)
    ordered = all(
        all(cd.whirl[k][m] == "backward" and cd.whirl[k][m + 1] == "forward"
            for m in np.flatnonzero(cd.kinds[k] != "axial")[::2])
        for k in range(1, CAMPBELL_SPEEDS.size))
    cross = []
    for name, hz_per_rpm in (("1× f_s", 1.0 / 60.0), ("f_o", kin.bpfo)):
        for rpm, m in studies.critical_speeds(cd, hz_per_rpm):
            k = int(np.argmin(np.abs(CAMPBELL_SPEEDS - rpm)))
            tag = "axial" if cd.kinds[k][m] == "axial" else cd.whirl[k][m]
            cross.append(f"{name} meets mode {m + 1} ({tag}) at {rpm:.0f} rpm")
    sec.body += [f"Each lateral pair is backward below forward at every speed > 0: "
                 f"{'yes' if ordered else 'no'}. Crossings (excitation lines vs modes): "
                 + ("; ".join(cross) if cross else "none") + ".", "",
                 "![Campbell diagram](campbell.png)", ""]
    sec.check("Campbell, 1000 rpm vs experiment", "1050 / 1590 Hz",
              f"{lateral[0]:.0f} / {lateral[2]:.0f} Hz", None)

    fig, ax = plots.plt.subplots(figsize=(11.0, 6.5), layout="constrained")
    colours = {"forward": "tab:red", "backward": "tab:blue", "": "tab:green"}
    for m in range(5):
        ax.plot(CAMPBELL_SPEEDS, cd.frequencies_hz[:, m], color="0.75", lw=0.8, zorder=1)
    for whirl, label in (("forward", "forward whirl (F)"), ("backward", "backward whirl (B)"),
                         ("", "axial (A)")):
        sel = cd.whirl == whirl
        if whirl == "":
            sel &= cd.kinds == "axial"
        ax.scatter(np.broadcast_to(CAMPBELL_SPEEDS[:, None], sel.shape)[sel],
                   cd.frequencies_hz[sel], s=9, color=colours[whirl], label=label, zorder=2)
    ax.plot(CAMPBELL_SPEEDS, f_s, color="0.2", ls="--", lw=1.0, label="1× ($f_s$)")
    ax.plot(CAMPBELL_SPEEDS, f_o, color="tab:purple", ls="-.", lw=1.0, label="$f_o$ (BPFO)")
    ax.plot([1000.0, 1000.0], [EXPERIMENT_1000_RPM["bounce"], EXPERIMENT_1000_RPM["rock"]], "k*",
            ms=9, label="experiment, 1000 rpm [16, 51]")
    ax.set_xlim(0.0, CAMPBELL_SPEEDS[-1])
    ax.set_ylim(0.0, 1.12 * cd.frequencies_hz.max())
    ax.set_xlabel("spindle speed (rpm)")
    ax.set_ylabel("natural frequency (Hz)")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(fontsize=8, loc="center right", ncol=2)
    ax.set_title("Campbell diagram: grinding spindle (Table 6), 100 N preload, static "
                 "equilibrium under gravity", fontsize=10)
    plots.save(fig, os.path.join(out, "campbell.png"))
    return sec


ITEMS: dict[str, Callable[[str, Progress], Section]] = {
    "tables": item_tables, "fig6": item_fig6, "fig7": item_fig7, "fig8": item_fig8,
    "figs9-11": item_figs9_11, "figs12-13": item_figs12_13, "campbell": item_campbell,
}


# --- the report ------------------------------------------------------------------------------
def write_report(out: str, names: Sequence[str], sections: dict[str, Section],
                 times: dict[str, float], total: float) -> str:
    lines = ["# Reproduction of the paper", "",
             f"Paper: *{PAPER}*.", "",
             f"Generated by `{PROG}` ({', '.join(names)}) on "
             f"{time.strftime('%Y-%m-%d %H:%M:%S %Z')}; run time {total:.1f} s. Every number "
             "stands beside the paper's value and the error; SI units, frames and signs of "
             "`CONVENTIONS.md`.", "", "## Summary", ""]
    rows = [[sections[n].title.split(":")[0], what, paper, ours, mark(ok)]
            for n in names for what, paper, ours, ok in sections[n].checks]
    lines += table(["item", "check", "paper", "ours", "agrees"], rows)
    lines += table(["item", "run time (s)"], [[n, f"{times[n]:.1f}"] for n in names])
    for n in names:
        lines += [f"## {sections[n].title}", ""] + sections[n].body
    path = os.path.join(out, "REPORT.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines).rstrip() + "\n")
    return path


def build_parser() -> common.Parser:
    p = common.parser(PROG, "Reproduce the paper's tables and figures: writes DIR/REPORT.md and "
                      "PNG figures, every number beside the paper's value and the error.",
                      config=False)
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created)")
    p.add_argument("--only", nargs="+", action="extend", choices=list(ITEMS), metavar="NAME",
                   help=f"run only these items: {', '.join(ITEMS)} (default: all)")
    return p


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    names = [n for n in ITEMS if n in (args.only or ITEMS)]
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise common.UsageError(f"--out {args.out}: not a directory")
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as e:
        raise common.UsageError(f"--out {args.out}: {e.strerror}") from None
    if not os.access(args.out, os.W_OK):
        raise common.UsageError(f"--out {args.out}: not writable")
    progress = Progress(len(names))
    sections, times = {}, {}
    for name in names:
        progress.item(name)
        start = time.perf_counter()
        sections[name] = ITEMS[name](args.out, progress)
        times[name] = time.perf_counter() - start
    path = write_report(args.out, names, sections, times, progress.elapsed())
    progress.step(f"wrote {path}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    return common.run(PROG, lambda: _main(argv), errors=(EquilibriumError, DivergenceError))


if __name__ == "__main__":
    raise SystemExit(main())
