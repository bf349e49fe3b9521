"""The paper's studies (Section 3) as plain functions for notebooks and reports: arrays in,
frozen dataclasses of arrays out, SI units (Hz, N, m, rad, s).

- :func:`paper_tables`: the modal tables at the preload-only state q = 0 (Tables 8–10).
- :func:`preload_sweep`: axial, bounce and rock frequencies vs axial preload (Fig 8).
- :func:`campbell_diagram`: natural frequencies and whirl vs speed; :func:`critical_speeds`
  where an excitation line (1× f_s, f_o, ...) meets a mode.
- :func:`loaded_modes`: the modes about the static equilibrium under a cutting wrench (Fig 12).
- :func:`bearing_force_over_revolution`: one bearing's load at a fixed displacement while the
  shaft turns once (Fig 6, Section 3.2); :func:`signal_period` measures its period.
- :func:`time_varying_stiffness`: a simulated response with the K^cg of Eq 54 along it
  (Figs 9–13) for one of the :data:`FORMULATIONS`: time-varying, standard or diagonal.
- :func:`line_levels`: the amplitude of named spectral lines against the local floor.

Nothing here draws, prints or knows the paper's numbers: :mod:`rotor_bearing_sim.reproduction`
runs these studies on the paper's configurations and checks them against the paper.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from ..config import SpindleConfig
from .bearing import Bearing
from .dynamics import Simulator
from .equilibrium import EquilibriumError, static_equilibrium
from .modal import ModalResults, campbell, eq68_frequencies, modal_analysis
from .rotor import Rotor, shaft_speed
from .spectra import characteristic_lines

#: configuration overrides of each stiffness formulation (Section 3.4): the time-varying K^cg
#: (balls orbit with the cage), the standard K_std (balls frozen, ψc = 0) and the diagonal
#: K_inc, D_inc (quasi-linear Eq 67 with the diagonals only; the nonlinear ball forces have no
#: diagonal variant). The first two keep the configured contact model.
FORMULATIONS: dict[str, dict[str, object]] = {
    "time_varying": {"model.cage_rotation": True, "model.coupling": "full"},
    "standard": {"model.cage_rotation": False, "model.coupling": "full"},
    "diagonal": {"model.cage_rotation": True, "model.contact_model": "quasi_linear",
                 "model.coupling": "diagonal"},
}


def set_bearings(config: SpindleConfig, **fields: object) -> SpindleConfig:
    """A copy of ``config`` with the given bearing fields (e.g. ``preload=70.0``,
    ``ball_count=5``, ``damping=40.0``; schema units) set on every bearing."""
    return config.with_parameters(**{f"bearings.{b.name}.{k}": v for b in config.bearings
                                     for k, v in fields.items()})


def formulation_config(config: SpindleConfig, formulation: str) -> SpindleConfig:
    """``config`` with the overrides of one of :data:`FORMULATIONS`."""
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation {formulation!r}: must be one of {', '.join(FORMULATIONS)}")
    return config.with_parameters(**FORMULATIONS[formulation])


def _operating_point(rotor: Rotor, operating_point: str) -> np.ndarray:
    if operating_point == "zero":
        return np.zeros(5)
    if operating_point == "equilibrium":
        return static_equilibrium(rotor)
    raise ValueError(f"operating_point {operating_point!r}: must be 'zero' or 'equilibrium'")


def _mode_groups(res: ModalResults) -> tuple[float, np.ndarray, np.ndarray]:
    """(axial, bounce pair, rock pair) in Hz: the axial mode, then the lower and the upper two
    lateral modes (each pair ascending)."""
    axial = [f for f, k in zip(res.frequencies_hz, res.kinds) if k == "axial"]
    lateral = np.sort([f for f, k in zip(res.frequencies_hz, res.kinds) if k != "axial"])
    if len(axial) != 1:
        raise ValueError(f"{len(axial)} axial modes at {res.speed_rpm:g} rpm: cannot tell the "
                         "axial, bounce and rock modes apart")
    return axial[0], lateral[:2], lateral[2:]


# --- modal studies ---------------------------------------------------------------------------
@dataclass(frozen=True)
class ModalTable:
    """Natural frequencies at q = 0, undamped (the paper's Tables 8–10).

    ``preload_equation`` and ``coupling`` used; ``speeds_rpm`` (S); ``frequencies_hz`` (S×5,
    ascending); ``kinds`` and ``whirl`` (S tuples of 5, see :class:`ModalResults`);
    ``eq68_hz`` (3: axial, bounce, rock of the closed form Eq 68, zero speed)."""

    preload_equation: str
    coupling: str
    speeds_rpm: np.ndarray
    frequencies_hz: np.ndarray
    kinds: tuple[tuple[str, ...], ...]
    whirl: tuple[tuple[str, ...], ...]
    eq68_hz: np.ndarray


def paper_tables(config: SpindleConfig, speeds_rpm: Sequence[float] = (0.0, 1000.0),
                 preload_equations: Sequence[str] = ("paper", "consistent"),
                 couplings: Sequence[str] = ("full", "diagonal")
                 ) -> dict[tuple[str, str], ModalTable]:
    """The modal tables of ``config`` at the preload-only state q = 0, without damping, as the
    paper computes Tables 8 (full, 0 rpm), 9 (full, 1000 rpm) and 10 (diagonal K_inc), for
    each preload equation (``model.preload_equation``) and coupling. Keys:
    ``(preload_equation, coupling)``."""
    out = {}
    for equation in preload_equations:
        rotor = Rotor(config.with_parameters(**{"model.preload_equation": equation}))
        for coupling in couplings:
            modes = campbell(rotor, speeds_rpm, np.zeros(5), coupling=coupling, damped=False)
            eq68 = eq68_frequencies(modes[0].stiffness_matrix, rotor.mass,
                                    rotor.inertia_diametral)
            out[(equation, coupling)] = ModalTable(
                equation, coupling, np.asarray(speeds_rpm, dtype=float),
                np.array([m.frequencies_hz for m in modes]), tuple(m.kinds for m in modes),
                tuple(m.whirl for m in modes), np.array(eq68))
    return out


@dataclass(frozen=True)
class PreloadSweep:
    """Natural frequencies vs axial preload (Fig 8).

    ``preloads_n`` (P, N, on every bearing); ``speeds_rpm`` (S); ``coupling``;
    ``operating_point`` ('zero' or 'equilibrium'); ``axial_hz`` (P×S); ``bounce_hz`` and
    ``rock_hz`` (P×S×2: the lower and the upper frequency of each pair, i.e. backward and
    forward whirl at speed with full coupling)."""

    preloads_n: np.ndarray
    speeds_rpm: np.ndarray
    coupling: str
    operating_point: str
    axial_hz: np.ndarray
    bounce_hz: np.ndarray
    rock_hz: np.ndarray


def preload_sweep(config: SpindleConfig, preloads_n: npt.ArrayLike,
                  speeds_rpm: npt.ArrayLike, coupling: str = "full",
                  operating_point: str = "zero") -> PreloadSweep:
    """Axial, bounce and rock frequencies (Hz) of ``config`` with each preload (N) on every
    bearing, at each speed (rpm), with the full K^cg or the diagonal K_inc (``coupling``), about
    q = 0 (preload only, as Tables 8–10) or the static equilibrium under the constant loads.
    Damping as configured."""
    preloads = np.asarray(preloads_n, dtype=float)
    speeds = np.asarray(speeds_rpm, dtype=float)
    axial = np.empty((preloads.size, speeds.size))
    bounce = np.empty((preloads.size, speeds.size, 2))
    rock = np.empty_like(bounce)
    for i, preload in enumerate(preloads):
        rotor = Rotor(set_bearings(config, preload=float(preload)))
        q = _operating_point(rotor, operating_point)
        for j, res in enumerate(campbell(rotor, speeds.tolist(), q, coupling=coupling)):
            axial[i, j], bounce[i, j], rock[i, j] = _mode_groups(res)
    return PreloadSweep(preloads, speeds, coupling, operating_point, axial, bounce, rock)


@dataclass(frozen=True)
class CampbellDiagram:
    """Natural frequencies vs speed.

    ``speeds_rpm`` (S); ``frequencies_hz`` and ``damping_ratios`` (S×5, ascending at each
    speed); ``kinds`` and ``whirl`` (S×5 strings: 'axial'/'lateral'; 'forward', 'backward' or
    ''); ``q`` (5: the operating point, m and rad); ``coupling``."""

    speeds_rpm: np.ndarray
    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    kinds: np.ndarray
    whirl: np.ndarray
    q: np.ndarray
    coupling: str


def campbell_diagram(config: SpindleConfig, speeds_rpm: npt.ArrayLike,
                     operating_point: str = "equilibrium", coupling: str | None = None
                     ) -> CampbellDiagram:
    """Campbell data of ``config`` over ``speeds_rpm`` (rpm) about the static equilibrium
    (default) or q = 0, with the configured coupling unless ``coupling`` is given."""
    rotor = Rotor(config)
    coupling = coupling or config.model.coupling
    q = _operating_point(rotor, operating_point)
    speeds = np.asarray(speeds_rpm, dtype=float)
    modes = campbell(rotor, speeds.tolist(), q, coupling=coupling)
    return CampbellDiagram(speeds,
                           np.array([m.frequencies_hz for m in modes]),
                           np.array([m.damping_ratios for m in modes]),
                           np.array([m.kinds for m in modes]),
                           np.array([m.whirl for m in modes]), q, coupling)


def critical_speeds(diagram: CampbellDiagram, hz_per_rpm: float) -> list[tuple[float, int]]:
    """Where the excitation line f = ``hz_per_rpm`` · rpm (1/60 for 1× f_s; the BPFO per rpm
    for f_o) meets a mode of ``diagram``: (speed rpm, mode index 0–4), by linear
    interpolation between its speeds, in order of mode then speed."""
    speeds = diagram.speeds_rpm
    out = []
    for m in range(diagram.frequencies_hz.shape[1]):
        d = hz_per_rpm * speeds - diagram.frequencies_hz[:, m]
        for k in np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0):
            out.append((float(speeds[k] - d[k] * (speeds[k + 1] - speeds[k]) / (d[k + 1] - d[k])),
                        m))
    return out


def loaded_modes(config: SpindleConfig, wrench: npt.ArrayLike, speed_rpm: float | None = None
                 ) -> ModalResults:
    """Modes at ``speed_rpm`` (default: the configured speed) about the static equilibrium
    under gravity, ``rotor.static_force`` and ``wrench`` [Fx, Fy, Fz, Mx, My] (N, N·m) at the
    cutting nose, with the configured coupling. Raises EquilibriumError."""
    rotor = Rotor(config)
    q = static_equilibrium(rotor, rotor.wrench_load(wrench))
    return modal_analysis(rotor, config.speed_rpm if speed_rpm is None else speed_rpm, q,
                          coupling=config.model.coupling)


# --- one bearing over one revolution (Fig 6) -------------------------------------------------
@dataclass(frozen=True)
class RevolutionLoads:
    """A bearing's load while the shaft turns once: ``t`` (n, s), ``shaft_angle`` φs and
    ``cage_angle`` ψc (n, rad), ``loads`` (n×5: Fx, Fy, Fz, Mx, My on the outer ring, N and
    N·m, preload reaction included)."""

    t: np.ndarray
    shaft_angle: np.ndarray
    cage_angle: np.ndarray
    loads: np.ndarray


def bearing_force_over_revolution(bearing: Bearing, displacement: npt.ArrayLike,
                                  shaft_speed: float, n: int = 4096) -> RevolutionLoads:
    """The load of ``bearing`` at the constant displacement q^b = ``displacement`` (5: m,
    rad) at n shaft angles φs = 2πk/n of one revolution at ``shaft_speed`` (rad/s); the cage
    follows at ψc = (Ωc/Ωs) φs (Section 3.2, Eqs 19–32)."""
    if not shaft_speed > 0.0:
        raise ValueError(f"shaft_speed must be positive, got {shaft_speed!r} rad/s")
    phi = 2.0 * math.pi * np.arange(int(n)) / int(n)
    psi = bearing.cage_ratio * phi
    qb = np.asarray(displacement, dtype=float)
    loads = np.array([bearing.load(qb, cage_angle=p) for p in psi])
    return RevolutionLoads(phi / shaft_speed, phi, psi, loads)


def signal_period(x: npt.ArrayLike, sample_interval: float, threshold: float = 0.1) -> float:
    """Fundamental period (s) of a sampled periodic signal ``x`` (at least two periods long).

    The squared-difference function d(L) = mean (x_{k+L} − x_k)², normalised by its running
    mean (the YIN pitch estimator): the first lag below ``threshold``, moved to the local
    minimum of d and refined by a parabola through its neighbours."""
    xc = np.asarray(x, dtype=float)
    xc = xc - xc.mean()
    lags = np.arange(1, xc.size // 2)
    if lags.size < 3 or not np.any(xc):
        raise ValueError("signal too short or constant: no period")
    d = np.array([np.mean((xc[lag:] - xc[:-lag]) ** 2) for lag in lags])
    normalised = d * lags / np.cumsum(d)
    below = np.flatnonzero(normalised < threshold)
    if below.size == 0:
        raise ValueError("no period shorter than half the signal")
    i = int(below[0])
    while i + 1 < d.size and d[i + 1] < d[i]:
        i += 1
    offset = 0.0
    if 0 < i < d.size - 1:
        a, b, c = d[i - 1], d[i], d[i + 1]
        curvature = a - 2.0 * b + c
        offset = 0.5 * (a - c) / curvature if curvature > 0.0 else 0.0
    return float((lags[i] + offset) * sample_interval)


# --- simulated response with its stiffness matrix (Figs 9–13) -------------------------------
@dataclass(frozen=True)
class StiffnessResponse:
    """A simulated response and the K^cg along it.

    ``formulation`` and the ``config`` simulated; ``t`` (N, s), ``q`` (N×5, m and rad),
    ``qdd`` (N×5, m/s² and rad/s²) at ``sample_rate`` (Hz); ``stiffness`` (M×5×5, the full
    K^cg of Eq 54 at the simulated state and cage angle, SI) at times ``matrix_t`` (M, s),
    ``matrix_rate`` (Hz)."""

    formulation: str
    config: SpindleConfig
    t: np.ndarray
    q: np.ndarray
    qdd: np.ndarray
    sample_rate: float
    matrix_t: np.ndarray
    stiffness: np.ndarray
    matrix_rate: float


def time_varying_stiffness(config: SpindleConfig, duration: float, *,
                           formulation: str = "time_varying", settle: float = 0.0,
                           wrench: npt.ArrayLike | None = None, matrix_rate: float = 512.0
                           ) -> StiffnessResponse:
    """Simulate ``config`` in one of the :data:`FORMULATIONS` for ``settle`` + ``duration`` s
    at constant speed and return the last ``duration`` s, with K^cg at about ``matrix_rate``
    (Hz; a whole divisor of the sample rate).

    The run starts at the initial state of ``config`` (default: at rest in the static
    equilibrium of the formulation's model under gravity and ``rotor.static_force``), shaft
    angle 0; ``wrench`` [Fx, Fy, Fz, Mx, My] (N, N·m) at the cutting nose
    (``rotor.cutting_nose_position``) is applied from t = 0, a step.
    K^cg is always the full matrix of Eq 54 at the simulated state (for 'diagonal' too: the
    dynamics use K_inc, D_inc, but its off-diagonal elements are still defined, as in Fig 11)."""
    cfg = formulation_config(config, formulation)
    sim = Simulator(cfg)
    if wrench is not None:
        sim.wrench = wrench
    rate = sim.sample_rate
    n_settle = int(round(settle * rate))
    n = int(round(duration * rate))
    if n < 2:
        raise ValueError(f"duration {duration!r} s: fewer than 2 samples at {rate:g} Hz")
    if n_settle:
        sim.run(n_settle)
    s = sim.run(n)
    every = max(1, int(round(rate / matrix_rate)))
    rows = np.arange(0, n, every)
    rotor = Rotor(cfg)
    omega = shaft_speed(cfg.speed_rpm)
    stiffness = np.array([rotor.stiffness_matrix(s.q[i], omega * s.t[i]) for i in rows])
    return StiffnessResponse(formulation, cfg, s.t, s.q, s.qdd, rate, s.t[rows], stiffness,
                             rate / every)


# --- spectral lines --------------------------------------------------------------------------
@dataclass(frozen=True)
class LineLevel:
    """A named spectral line: ``frequency_hz``; ``amplitude`` (the largest within the
    tolerance, unit of the signal); ``floor`` (median amplitude of the band around it, the
    line's own bins excluded)."""

    frequency_hz: float
    amplitude: float
    floor: float

    @property
    def above_floor_db(self) -> float:
        return 20.0 * math.log10(self.amplitude / self.floor) if self.floor > 0 else math.inf


def line_levels(frequencies_hz: npt.ArrayLike, amplitudes: npt.ArrayLike,
                lines: Mapping[str, float], tolerance_hz: float, band_hz: float
                ) -> dict[str, LineLevel]:
    """Each line of ``lines`` (name → Hz) in an amplitude spectrum (from
    :func:`spectra.amplitude_spectrum`): its amplitude within ± ``tolerance_hz`` and the floor,
    the median amplitude within ± ``band_hz`` outside that. Lines beyond the spectrum are
    left out."""
    f = np.asarray(frequencies_hz, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    out = {}
    for name, freq in lines.items():
        dist = np.abs(f - freq)
        near = dist <= tolerance_hz
        if not 0.0 < freq <= f[-1] or not near.any():
            continue
        band = (dist <= band_hz) & ~near & (f > 0.0)
        floor = float(np.median(a[band])) if band.any() else 0.0
        out[name] = LineLevel(float(freq), float(a[near].max()), floor)
    return out


# --- the twin's lines, for naming spectral peaks ----------------------------------------------
@dataclass(frozen=True)
class Mode:
    """A natural frequency as a characteristic line: ``name`` (f_n1, ...), ``frequency_hz``,
    ``kind`` ('axial' / 'lateral') and ``whirl`` ('forward', 'backward' or '')."""

    name: str
    frequency_hz: float
    kind: str
    whirl: str


def spindle_lines(config: SpindleConfig, speed_rpm: float | None = None, *, harmonics: int = 4,
                  sidebands: int = 2, f_max: float | None = None
                  ) -> tuple[dict[str, float], list[Mode]]:
    """The twin's characteristic lines (Hz) at ``speed_rpm`` (default: the configured speed)
    and its natural frequencies from :func:`modal_analysis` about the static equilibrium
    (q = 0 if there is none), with the configured coupling, damped.

    Bearings of one geometry give unprefixed names; otherwise each bearing's lines are
    prefixed '<name>.'. Returns ``(lines, modes)``: lines up to ``f_max``, every mode."""
    rpm = config.speed_rpm if speed_rpm is None else speed_rpm
    rotor = Rotor(config)
    by_freqs: dict[tuple, list[str]] = {}
    for b in rotor.bearings:
        fr = b.frequencies(rpm)
        by_freqs.setdefault((fr.f_c, fr.bpfo, fr.bpfi, fr.bsf), []).append(b.name)
    try:
        q = static_equilibrium(rotor)
    except EquilibriumError:
        q = None
    res = modal_analysis(rotor, rpm, q, coupling=config.model.coupling)
    modes = [Mode(f"f_n{i + 1}", float(f), kind, whirl)
             for i, (f, kind, whirl) in enumerate(zip(res.frequencies_hz, res.kinds, res.whirl))]
    natural = {m.name: m.frequency_hz for m in modes}
    lines: dict[str, float] = {}
    for (f_c, f_o, bpfi, bsf), names in by_freqs.items():
        prefix = "" if len(by_freqs) == 1 else "+".join(names) + "."
        lines.update(characteristic_lines(rpm / 60.0, f_c, f_o, bpfi, bsf, harmonics=harmonics,
                                          sidebands=sidebands, natural_hz=natural,
                                          f_max=f_max, prefix=prefix))
    return dict(sorted(lines.items(), key=lambda kv: kv[1])), modes
