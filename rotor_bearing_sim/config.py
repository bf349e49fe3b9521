"""The one configuration schema, for the node and every CLI.

Written as a ROS 2 parameters file (``spindle_sim: ros__parameters: ...``); nested keys flatten to
dotted parameter names (``bearings.left.ball_count``). :func:`parse_parameters` turns the flat
mapping into frozen, validated dataclasses: the model core never sees raw dicts. Every bad or
missing value raises :class:`ConfigError` naming the parameter, the value and what is allowed.

The defaults are the embedded grinding spindle of the paper's Table 6 (also shipped as
``config/grinding_spindle.yaml``), with the unbalance (μa = μb = 18 µm) and ball damping
(C_v = 40 N·s/m) the paper uses for the same spindle in Section 3.4.
"""
from __future__ import annotations

import cmath
import math
import os
import sysconfig
from dataclasses import dataclass, field, fields, is_dataclass, replace
from typing import Any, Iterable, Iterator, Mapping, Sequence

import yaml

from . import schema
from .schema import (  # noqa: F401
    ROS_BUILTIN_PARAMETERS,
    ConfigError,
    ListSpec,
    ParamSpec,
    flatten,
    load_yaml,
    parse_override,
    unflatten,
)
from .schema import check as _check

NODE_NAME = "spindle_sim"
DOF_NAMES = ("x", "y", "z", "theta_x", "theta_y")
LOAD_NAMES = ("fx", "fy", "fz", "mx", "my")
MIN_CONFORMITY = 0.501  # smallest groove radius / ball diameter (Hertz point contact)


# --- the schema -------------------------------------------------------------------------------
_P = ParamSpec
GLOBAL_SPECS: tuple[ParamSpec, ...] = (
    _P("speed_rpm", float, 1000.0, "rpm", "spindle speed Ωs·60/2π about +Z_s", 0.0, 200000.0,
       read_only=False),
    _P("rotor.mass", float, 5.5, "kg", "rotor (disk + shaft) mass m", 0.0, 1e5, low_open=True),
    _P("rotor.inertia_diametral", float, 0.05177, "kg·m²", "diametral moment of inertia I_d "
       "about X_s / Y_s through the mass centre", 0.0, 1e5, low_open=True),
    _P("rotor.inertia_polar", float, 0.0044, "kg·m²", "polar moment of inertia I_p about Z_s",
       0.0, 1e5),
    _P("rotor.gravity", list, [0.0, -9.81, 0.0], "m/s²", "gravity vector in X_s Y_s Z_s",
       high=1e4, length=3),
    _P("rotor.eccentricity_a", float, 18e-6, "m", "mass-centre eccentricity μa (Eq 18)", -0.01,
       0.01),
    _P("rotor.eccentricity_b", float, 18e-6, "m", "mass-centre eccentricity μb (Eq 18)", -0.01,
       0.01),
    _P("rotor.static_force", list, [0.0, 0.0, 0.0, 0.0, 0.0], "N, N·m",
       "constant load [Fx, Fy, Fz, Mx, My] at the mass centre (e.g. a belt pull)", high=1e9,
       length=5),
    _P("rotor.cutting_nose_position", float, 0.2105, "m",
       "signed axial position of the cutting nose from the mass centre (where the cutting "
       "wrench acts)", -10.0, 10.0),
    _P("model.preload_equation", str, "consistent", "",
       "preload contact angle from Eq 23: 'consistent' (axial force Nb·P·sin α_p) or 'paper' "
       "(sin α_o as printed, reproduces the paper's tables)", choices=("consistent", "paper")),
    _P("model.contact_model", str, "nonlinear", "",
       "restoring force: 'nonlinear' ball forces (Eqs 25-32, 55-59) or 'quasi_linear' "
       "K^cg(q)q + D^cg(q)q̇ (Eq 67)", choices=("nonlinear", "quasi_linear")),
    _P("model.cage_rotation", bool, True, "",
       "balls orbit with the cage (time-varying K^cg); false freezes them (standard K_std)"),
    _P("model.coupling", str, "full", "",
       "'full' K^cg, D^cg or 'diagonal' (K_inc, D_inc; quasi_linear dynamics and modal only)",
       choices=("full", "diagonal")),
    _P("simulation.sample_rate", float, 25600.0, "Hz", "output sample rate", 1.0, 1e7,
       low_open=True),
    _P("simulation.steps_per_sample", int, 2, "", "RK4 steps per output sample", 1, 10000),
    _P("simulation.initial_state", str, "equilibrium", "",
       "start at the static 'equilibrium' under gravity and constant loads, or at 'zero'",
       choices=("equilibrium", "zero")),
    _P("simulation.max_ball_deformation", float, 1e-4, "m",
       "divergence guard: a ball deformation S_j − S_o beyond this stops the run", 0.0, 1.0,
       low_open=True),
    _P("real_time_factor", float, 1.0, "", "simulated seconds per wall second; 0 = as fast "
       "as possible", 0.0, 1000.0, read_only=False),
    _P("publish_rate", float, 10.0, "Hz", "rate of the array messages", 0.1, 10000.0),
    _P("publish_clock", bool, True, "", "publish simulation time on /clock"),
    _P("max_cutting_force", float, 1e4, "N", "a cutting_force message with a larger force "
       "magnitude is rejected", 0.0, 1e9, low_open=True, read_only=False),
    _P("max_cutting_moment", float, 1e3, "N·m", "a cutting_force message with a larger moment "
       "magnitude about X_s, Y_s is rejected (torque.z, about the spin axis, is ignored)", 0.0,
       1e9, low_open=True, read_only=False),
    _P("stiffness_decimation", int, 8, "", "K^cg of every n-th sample on stiffness/samples "
       "(8: 3.2 kHz at 25.6 kHz, Nyquist far above f_o); 0 = topic off", 0, 1000000),
    _P("max_duration", float, 0.0, "s", "simulated seconds after which the node exits with "
       "status 0; 0 = unlimited", 0.0, 1e9),
    _P("wait_for_subscribers", int, 0, "", "hold simulation time at 0 until every array topic "
       "and spindle_config has this many subscribers (e.g. 1 for a recorder that must see "
       "everything); 0 = start at once", 0, 1000),
    _P("faults.seed", int, 0, "", "seed of the random fault quantities (ball diameters from "
       "ball_diameter_std, cage slip) and of the accelerometer noise", 0, 2 ** 31 - 1),
    _P("bearings.names", list, ["left", "right"], "", "bearing names; each has "
       "bearings.<name>.<field> parameters", reserved=("names",)),
)

BEARING_SPECS: tuple[ParamSpec, ...] = (
    _P("position", float, None, "m", "signed axial position from the mass centre along Z_s "
       "(right bearing +L_r, left −L_l)", -10.0, 10.0),
    _P("ball_count", int, 16, "", "number of balls Nb", 3, 200),
    _P("ball_diameter", float, 0.00794, "m", "ball diameter D_b", 0.0, 1.0, low_open=True),
    _P("pitch_diameter", float, 0.054, "m", "ball-set pitch diameter d_m = 2 r_m", 0.0, 10.0,
       low_open=True),
    _P("inner_groove_radius", float, 0.00408, "m", "inner race groove curvature radius r_i",
       0.0, 1.0, low_open=True),
    _P("outer_groove_radius", float, 0.00461, "m", "outer race groove curvature radius r_o",
       0.0, 1.0, low_open=True),
    _P("contact_angle_deg", float, 15.0, "deg", "free (unloaded) contact angle α_o; must be 0 "
       "when diametral_clearance sets it", 0.0, 89.0),
    _P("diametral_clearance", float, 0.0, "m", "diametral clearance S_d; > 0 derives "
       "α_o = arccos(1 − S_d/(2 S_o)) (Section 2.3)", 0.0, 0.01),
    _P("preload", float, 100.0, "N", "axial preload F_a (Eqs 22-23)", 0.0, 1e6),
    _P("youngs_modulus", float, 208e9, "Pa", "Young's modulus of balls and rings", 0.0, 1e13,
       low_open=True),
    _P("poisson_ratio", float, 0.3, "", "Poisson's ratio of balls and rings", 0.0, 0.5),
    _P("hertz_constant", float, 0.0, "N/m^1.5", "load-deflection constant K̄ (Eq 24); 0 = from "
       "Hertz point-contact theory", 0.0, 1e15),
    _P("damping", float, 40.0, "N·s/m", "viscous damping per ball contact C_v (Eq 55)", 0.0,
       1e8),
)


SPALL_PROFILES = ("rectangular", "half_sine")


@dataclass(frozen=True)
class Spall:
    """A localized defect (CONVENTIONS.md, "Faults and sensors"): arc ``width`` (m), ``depth``
    (m; 0 = none), ``profile`` over the width, width growth ``growth_rate`` (m per simulated
    second) up to ``max_width`` (m; 0 = no limit)."""

    width: float = 1e-3
    depth: float = 0.0
    profile: str = "rectangular"
    growth_rate: float = 0.0
    max_width: float = 0.0

    @property
    def active(self) -> bool:
        return self.depth > 0.0 and (self.width > 0.0 or self.growth_rate > 0.0)


@dataclass(frozen=True)
class RaceSpall(Spall):
    """A spall on a race centred at ``position_deg``: on the outer race a fixed-frame angle,
    on the inner race an angle on the shaft."""

    position_deg: float = 0.0


@dataclass(frozen=True)
class BallSpall(Spall):
    """A spall on ball ``index`` (1…Nb) at initial spin angle ``phase_deg``; ``width`` is the
    arc on the ball. It meets the outer race at spin angle 0 and the inner race at 180°."""

    index: int = 1
    phase_deg: float = 0.0


@dataclass(frozen=True)
class Waviness:
    """Race waviness w = Σ_l A_l cos(l θ + ψ_l): ``orders`` l, ``amplitudes`` A_l (m),
    ``phases_deg`` ψ_l, one each per order."""

    orders: tuple[int, ...] = ()
    amplitudes: tuple[float, ...] = ()
    phases_deg: tuple[float, ...] = ()


@dataclass(frozen=True)
class BearingFaults:
    """Every fault of one bearing (all absent by default: a healthy bearing). Ball diameter
    deviations ΔD_j (m) are given per ball or drawn from ``ball_diameter_std`` (m) with
    ``faults.seed``; ``cage_slip`` is the standard deviation of the cage speed as a fraction of
    its nominal speed (band-limited, seeded)."""

    outer_race: RaceSpall = RaceSpall(position_deg=270.0)
    inner_race: RaceSpall = RaceSpall()
    ball: BallSpall = BallSpall()
    outer_waviness: Waviness = Waviness()
    inner_waviness: Waviness = Waviness()
    ball_diameter_deviations: tuple[float, ...] = ()
    ball_diameter_std: float = 0.0
    cage_slip: float = 0.0

    @property
    def any(self) -> bool:
        """Whether any fault is present (else the kernel takes its healthy path)."""
        return self != BearingFaults()


def _spall_specs(part: str, what: str, default: Spall) -> Iterator[ParamSpec]:
    key = f"faults.{part}."
    if isinstance(default, RaceSpall):
        where = "fixed-frame angle" if part == "outer_race" else "angle on the shaft"
        yield _P(key + "position_deg", float, default.position_deg, "deg",
                 f"{what} spall: centre, {where}", -360.0, 360.0, read_only=False)
    yield from (
        _P(key + "width", float, default.width, "m", f"{what} spall: arc width along the race",
           0.0, 0.05, read_only=False),
        _P(key + "depth", float, default.depth, "m", f"{what} spall: depth (0 = no spall; the "
           "effective depth is at most D_b/2 − √(D_b²/4 − w²/4))", 0.0, 1e-3, read_only=False),
        _P(key + "profile", str, default.profile, "", f"{what} spall: depth profile over the "
           "width", choices=SPALL_PROFILES, read_only=False),
        _P(key + "growth_rate", float, default.growth_rate, "m/s", f"{what} spall: width "
           "growth per simulated second", 0.0, 1.0, read_only=False),
        _P(key + "max_width", float, default.max_width, "m", f"{what} spall: largest width "
           "reached by growth (0 = no limit)", 0.0, 0.05, read_only=False),
    )


def _waviness_specs(part: str, what: str) -> tuple[ParamSpec, ...]:
    key = f"faults.{part}."
    return (ListSpec(key + "orders", list, (), "", f"{what} waviness: orders l (lobes per "
                     "revolution)", 1, 1000, read_only=False, item=int),
            ListSpec(key + "amplitudes", list, (), "m", f"{what} waviness: amplitude per order",
                     -1e-4, 1e-4, read_only=False),
            ListSpec(key + "phases_deg", list, (), "deg", f"{what} waviness: phase per order",
                     -360.0, 360.0, read_only=False))


_NO_FAULTS = BearingFaults()
#: per-bearing fault parameters (``bearings.<name>.faults.…``), all settable while running
FAULT_SPECS: tuple[ParamSpec, ...] = (
    tuple(_spall_specs("outer_race", "outer-race", _NO_FAULTS.outer_race))
    + tuple(_spall_specs("inner_race", "inner-race", _NO_FAULTS.inner_race))
    + tuple(_spall_specs("ball", "ball", _NO_FAULTS.ball))
    + (_P("faults.ball.index", int, 1, "", "ball spall: which ball (1…Nb)", 1, 200,
          read_only=False),
       _P("faults.ball.phase_deg", float, 0.0, "deg", "ball spall: initial spin angle (0: at "
          "the outer race)", -360.0, 360.0, read_only=False))
    + _waviness_specs("outer_waviness", "outer-race") + _waviness_specs("inner_waviness",
                                                                        "inner-race")
    + (ListSpec("faults.ball_diameter_deviations", list, (), "m", "diameter deviation ΔD_j of "
                "each ball (none or one per ball)", -1e-4, 1e-4, read_only=False),
       _P("faults.ball_diameter_std", float, 0.0, "m", "standard deviation of ball diameters "
          "drawn with faults.seed (instead of ball_diameter_deviations)", 0.0, 1e-4,
          read_only=False),
       _P("faults.cage_slip", float, 0.0, "", "standard deviation of the cage speed as a "
          "fraction of its nominal speed (band-limited, seeded; e.g. 0.01-0.02)", 0.0, 0.2,
          read_only=False)))


def _bearing_faults(vals: Mapping[str, Any], bearing: str, ball_count: int) -> BearingFaults:
    """The validated faults of one bearing from the flat values (absent: the defaults)."""
    key = f"bearings.{bearing}.faults"

    def group(cls: type, name: str, default: Any) -> Any:
        return cls(**{f.name: vals.get(f"{key}.{name}.{f.name}", getattr(default, f.name))
                      for f in fields(cls)})

    kw = {}
    for f in fields(BearingFaults):
        default = getattr(_NO_FAULTS, f.name)
        kw[f.name] = (group(type(default), f.name, default) if is_dataclass(default)
                      else vals.get(f"{key}.{f.name}", default))
    faults = BearingFaults(**kw)
    for part in ("outer_waviness", "inner_waviness"):
        w = getattr(faults, part)
        if not len(w.orders) == len(w.amplitudes) == len(w.phases_deg):
            raise ConfigError(f"parameter '{key}.{part}.amplitudes' = {list(w.amplitudes)!r}: "
                              f"orders, amplitudes and phases_deg need one entry per order "
                              f"(orders {list(w.orders)!r})")
    deviations = faults.ball_diameter_deviations
    if deviations and len(deviations) != ball_count:
        raise ConfigError(f"parameter '{key}.ball_diameter_deviations' = {list(deviations)!r}: "
                          f"must have one entry per ball ({ball_count})")
    if deviations and faults.ball_diameter_std > 0.0:
        raise ConfigError(f"parameter '{key}.ball_diameter_std' = {faults.ball_diameter_std!r}:"
                          " give either ball_diameter_deviations or ball_diameter_std")
    if faults.ball.index > ball_count:
        raise ConfigError(f"parameter '{key}.ball.index' = {faults.ball.index!r}: must be in "
                          f"[1, {ball_count}] (ball_count)")
    for part in ("outer_race", "inner_race", "ball"):
        s = getattr(faults, part)
        if 0.0 < s.max_width < s.width:
            raise ConfigError(f"parameter '{key}.{part}.max_width' = {s.max_width!r}: must be "
                              f"0 (no limit) or at least the width {s.width!r} m")
    return faults


def fault_parameters(name: str, faults: BearingFaults) -> dict[str, Any]:
    """The flat ``bearings.<name>.faults.…`` parameters of ``faults`` (lists for tuples; an
    empty list is left out, as a ROS 2 parameters file cannot type it)."""
    out: dict[str, Any] = {}
    for f in fields(faults):
        v = getattr(faults, f.name)
        items = ({f"{f.name}.{g.name}": getattr(v, g.name) for g in fields(v)}
                 if is_dataclass(v) else {f.name: v})
        out.update({f"bearings.{name}.faults.{k}": list(x) if isinstance(x, tuple) else x
                    for k, x in items.items() if x != ()})
    return out


# --- housing accelerometers ------------------------------------------------------------------
SENSOR_DIRECTIONS = ("x", "y", "z")
SENSOR_PREFIX = "sensors.accelerometers"


@dataclass(frozen=True)
class AccelerometerConfig:
    """One housing accelerometer (CONVENTIONS.md, "Faults and sensors"): on the housing of
    bearing ``bearing``, along ``direction`` (x, y, z of X_s Y_s Z_s); the housing is a linear
    single-DOF resonator m_h ẍ_h + c_h ẋ_h + k_h x_h = F^b_d(t) − F^b_d(0) of resonance
    ``natural_frequency`` f_h (Hz), ``damping_ratio`` ζ_h and modal ``mass`` m_h (kg), driven
    by the bearing's load on its outer ring; the sensor reads ẍ_h (m/s²) plus Gaussian noise of
    ``noise_rms`` (m/s², seeded by ``faults.seed``). The housing does not act back on the rotor.

    Defaults: a housing resonance at 4 kHz with ζ_h = 0.05 and 1 kg. Bearing impacts excite
    housing and transducer resonances of a few kHz to tens of kHz (McFadden & Smith, J. Sound
    Vib. 96 (1984) 69-82; Randall & Antoni, MSSP 25 (2011) 485-520, §2); bolted housings have
    damping ratios of a few per cent. 4 kHz lies well below the output Nyquist frequency
    (12.8 kHz at 25.6 kHz) and is resolved by the 51.2 kHz RK4 step (ω_h h = 0.49). The noise,
    0.05 m/s² rms, is a piezoelectric accelerometer's broadband floor with some machine
    background."""

    name: str
    bearing: str
    direction: str
    natural_frequency: float = 4000.0
    damping_ratio: float = 0.05
    mass: float = 1.0
    noise_rms: float = 0.05

    @property
    def stiffness(self) -> float:
        """k_h = m_h (2π f_h)², N/m."""
        return self.mass * (2.0 * math.pi * self.natural_frequency) ** 2

    @property
    def damping(self) -> float:
        """c_h = 2 ζ_h √(k_h m_h), N·s/m."""
        return 2.0 * self.damping_ratio * math.sqrt(self.stiffness * self.mass)


_SENSOR = AccelerometerConfig("", "", "x")
#: per-sensor parameters ``sensors.accelerometers.<name>.<field>`` (read-only: they shape the
#: ``accelerometers`` topic); ``bearing`` and ``direction`` have no default for a new name
SENSOR_SPECS: tuple[ParamSpec, ...] = (
    _P("bearing", str, None, "", "the bearing whose housing carries the sensor (one of "
       "bearings.names)"),
    _P("direction", str, None, "", "measuring axis (of X_s Y_s Z_s)",
       choices=SENSOR_DIRECTIONS),
    _P("natural_frequency", float, _SENSOR.natural_frequency, "Hz", "housing resonance f_h",
       0.0, 1e6, low_open=True),
    _P("damping_ratio", float, _SENSOR.damping_ratio, "", "housing damping ratio ζ_h", 0.0,
       10.0, low_open=True),
    _P("mass", float, _SENSOR.mass, "kg", "housing modal mass m_h", 1e-6, 1e5),
    _P("noise_rms", float, _SENSOR.noise_rms, "m/s²", "Gaussian measurement noise (seeded by "
       "faults.seed)", 0.0, 1e6),
)
SENSOR_NAMES_SPEC = _P(f"{SENSOR_PREFIX}.names", list, None, "", "housing accelerometer "
                       f"names; each has {SENSOR_PREFIX}.<name>.<field> parameters (default: "
                       "<bearing>_x and <bearing>_y for every bearing)", forbid=".,",
                       noun="sensor names", reserved=("names", "t"))


def default_accelerometers(bearing_names: Sequence[str]) -> tuple[AccelerometerConfig, ...]:
    """One ``x`` and one ``y`` sensor per bearing, named ``<bearing>_x``, ``<bearing>_y``."""
    return tuple(AccelerometerConfig(f"{b}_{d}", b, d) for b in bearing_names for d in "xy")


def sensor_specs(sensor_names: Sequence[str] | None, bearing_names: Sequence[str]
                 ) -> list[ParamSpec]:
    """The sensor parameters with full dotted names and defaults: ``sensor_names`` None means
    the default sensors of ``bearing_names`` (whose bearing and direction are defaults too)."""
    defaults = {s.name: s for s in default_accelerometers(bearing_names)}
    names = list(defaults) if sensor_names is None else list(sensor_names)
    out = [replace(SENSOR_NAMES_SPEC, default=list(defaults) if sensor_names is None else None)]
    for n in names:
        base = defaults.get(n) if sensor_names is None else None
        out += [replace(s, name=f"{SENSOR_PREFIX}.{n}.{s.name}",
                        default=getattr(base, s.name) if base is not None else s.default)
                for s in SENSOR_SPECS]
    return out


def _sensor_field_spec(name: str) -> ParamSpec | None:
    """The spec of a ``sensors.accelerometers.<sensor>.<field>`` name (any sensor)."""
    prefix, _, rest = name.partition(SENSOR_PREFIX + ".")
    sensor, _, fld = rest.rpartition(".")
    if prefix or not sensor:
        return None
    return next((replace(s, name=name) for s in SENSOR_SPECS if s.name == fld), None)


def _accelerometers(vals: Mapping[str, Any], bearing_names: Sequence[str]
                    ) -> tuple[AccelerometerConfig, ...]:
    """The validated sensors of the flat values (``names`` absent: the defaults)."""
    key = SENSOR_NAMES_SPEC.name
    names = vals.get(key)
    given = None if names is None else [str(n) for n in names]
    specs = sensor_specs(given, bearing_names)
    sensors = given or [a.name for a in default_accelerometers(bearing_names)]
    known = {s.name for s in specs}
    for name in vals:
        if name.startswith(SENSOR_PREFIX + ".") and name not in known:
            raise ConfigError(f"unknown parameter '{name}': "
                              f"'{name[len(SENSOR_PREFIX) + 1:].rpartition('.')[0]}' is not "
                              f"in {key} {sensors!r}")
    out, kw = [], {}
    for spec in specs[1:]:
        sensor, fld = spec.name[len(SENSOR_PREFIX) + 1:].rsplit(".", 1)
        if spec.name in vals:
            kw[fld] = vals[spec.name]
        elif spec.default is None:
            raise ConfigError(f"parameter '{spec.name}' is missing: every sensor in {key} "
                              "needs one, " + ("one of bearings.names " + repr(list(bearing_names))
                                               if fld == "bearing" else spec.allowed()))
        else:
            kw[fld] = spec.default
        if fld == SENSOR_SPECS[-1].name:
            if kw["bearing"] not in bearing_names:
                raise ConfigError(f"parameter '{SENSOR_PREFIX}.{sensor}.bearing' = "
                                  f"{kw['bearing']!r}: must be one of bearings.names "
                                  f"{list(bearing_names)!r}")
            out.append(AccelerometerConfig(name=sensor, **kw))
            kw = {}
    return tuple(out)


# --- the typed configuration -----------------------------------------------------------------
@dataclass(frozen=True)
class BearingConfig:
    """One angular contact ball bearing (SI units; angles in degrees only in ``*_deg``)."""

    name: str
    position: float
    ball_count: int = 16
    ball_diameter: float = 0.00794
    pitch_diameter: float = 0.054
    inner_groove_radius: float = 0.00408
    outer_groove_radius: float = 0.00461
    contact_angle_deg: float = 15.0
    diametral_clearance: float = 0.0
    preload: float = 100.0
    youngs_modulus: float = 208e9
    poisson_ratio: float = 0.3
    hertz_constant: float = 0.0
    damping: float = 40.0
    faults: BearingFaults = BearingFaults()


@dataclass(frozen=True)
class RotorConfig:
    mass: float = 5.5
    inertia_diametral: float = 0.05177
    inertia_polar: float = 0.0044
    gravity: tuple[float, float, float] = (0.0, -9.81, 0.0)
    eccentricity_a: float = 18e-6
    eccentricity_b: float = 18e-6
    static_force: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)
    cutting_nose_position: float = 0.2105


@dataclass(frozen=True)
class ModelOptions:
    preload_equation: str = "consistent"
    contact_model: str = "nonlinear"
    cage_rotation: bool = True
    coupling: str = "full"


@dataclass(frozen=True)
class SimulationConfig:
    sample_rate: float = 25600.0
    steps_per_sample: int = 2
    initial_state: str = "equilibrium"
    max_ball_deformation: float = 1e-4

    @property
    def step(self) -> float:
        """Integrator step h = 1/(sample_rate·steps_per_sample), s."""
        return 1.0 / (self.sample_rate * self.steps_per_sample)


@dataclass(frozen=True)
class FaultSettings:
    """Global fault settings: ``seed`` of the random fault quantities and sensor noise."""

    seed: int = 0


@dataclass(frozen=True)
class TwinConfig:
    """Settings of the ROS 2 node (ignored by the offline CLIs)."""

    real_time_factor: float = 1.0
    publish_rate: float = 10.0
    publish_clock: bool = True
    max_cutting_force: float = 1e4
    max_cutting_moment: float = 1e3
    stiffness_decimation: int = 8
    max_duration: float = 0.0
    wait_for_subscribers: int = 0


def _default_bearings() -> tuple[BearingConfig, ...]:
    return (BearingConfig("left", -0.0875), BearingConfig("right", 0.174))


@dataclass(frozen=True)
class SpindleConfig:
    """The whole configuration. Defaults: the grinding spindle of Table 6."""

    speed_rpm: float = 1000.0
    rotor: RotorConfig = field(default_factory=RotorConfig)
    bearings: tuple[BearingConfig, ...] = field(default_factory=_default_bearings)
    model: ModelOptions = field(default_factory=ModelOptions)
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    twin: TwinConfig = field(default_factory=TwinConfig)
    faults: FaultSettings = field(default_factory=FaultSettings)
    sensors: tuple[AccelerometerConfig, ...] = default_accelerometers(
        [b.name for b in _default_bearings()])

    def bearing(self, name: str) -> BearingConfig:
        for b in self.bearings:
            if b.name == name:
                return b
        raise ConfigError(f"no bearing named '{name}': bearings.names is "
                          f"{[b.name for b in self.bearings]}")

    def with_parameters(self, **overrides: Any) -> "SpindleConfig":
        """A copy with flat parameters replaced, e.g. ``{'bearings.left.preload': 70.0}``."""
        flat = to_parameters(self)
        flat.update(overrides)
        return parse_parameters(flat)


#: where :func:`to_yaml` puts the characteristic frequencies, and their keys: the contact
#: angle used (deg; the operating angle α_p), f_s, f_c (= FTF), BPFO, BPFI, BSF (Hz)
FREQUENCIES_PREFIX = "characteristic_frequencies"
FREQUENCY_KEYS = ("contact_angle_deg", "f_s", "f_c", "bpfo", "bpfi", "bsf")

_SECTIONS = {"rotor": "rotor", "model": "model", "simulation": "simulation",
             "faults": "faults"}
_TWIN = ("real_time_factor", "publish_rate", "publish_clock", "max_cutting_force",
         "max_cutting_moment", "stiffness_decimation", "max_duration", "wait_for_subscribers")


def global_spec(name: str) -> ParamSpec | None:
    for s in GLOBAL_SPECS:
        if s.name == name:
            return s
    return None


def _schema_spec(name: str) -> ParamSpec:
    """The spec of a global parameter the code itself names (every field of the configuration
    sections is one), not of a name from the user."""
    spec = global_spec(name)
    assert spec is not None, f"no global parameter {name!r} in the schema"
    return spec


def bearing_spec(field_name: str) -> ParamSpec | None:
    for s in BEARING_SPECS + FAULT_SPECS:
        if s.name == field_name:
            return s
    return None


def specs_for(names: Sequence[str], named: bool = False,
              sensor_names: Sequence[str] | None = None) -> list[ParamSpec]:
    """Every parameter spec (global, per bearing with its faults, per sensor) for the given
    bearing and sensor names (None: the default sensors), with full dotted names and the
    defaults of the embedded configuration. ``named``: the configuration gives
    ``bearings.names`` itself, so no bearing has a default position."""
    out = list(GLOBAL_SPECS)
    defaults = {b.name: b for b in _default_bearings()}
    for n in names:
        base = defaults.get(n)
        for s in BEARING_SPECS:
            default = getattr(base, s.name) if base is not None else s.default
            if named and s.name == "position":
                default = None
            out.append(replace(s, name=f"bearings.{n}.{s.name}", default=default))
        out += [replace(s, name=f"bearings.{n}.{s.name}") for s in FAULT_SPECS]
    return out + sensor_specs(sensor_names, names)


def validate_parameter(name: str, value: Any, bearing_names: Sequence[str]) -> Any:
    """Check one flat parameter; returns its normalised value or raises ConfigError."""
    spec = global_spec(name)
    if name == SENSOR_NAMES_SPEC.name:
        spec = SENSOR_NAMES_SPEC
    elif spec is None and name.startswith(SENSOR_PREFIX + "."):
        spec = _sensor_field_spec(name)
    if spec is None and name.startswith("bearings."):
        parts = name.split(".")
        if len(parts) >= 3 and parts[1] in bearing_names:
            spec = bearing_spec(".".join(parts[2:]))
    if spec is None:
        parts = name.split(".")
        if len(parts) >= 3 and parts[0] == "bearings" and bearing_spec(".".join(parts[2:])):
            raise ConfigError(f"unknown parameter '{name}': '{parts[1]}' is not in "
                              f"bearings.names {list(bearing_names)!r}")
        raise ConfigError(f"unknown parameter '{name}'")
    return _check(spec, name, value)


def parse_parameters(params: Mapping[str, Any]) -> SpindleConfig:
    """Flat ``{dotted name: value}`` → validated :class:`SpindleConfig`.

    Absent parameters take the schema defaults, except ``bearings.<name>.position``: a
    configuration that gives ``bearings.names`` places every bearing it names (only the
    embedded default's bearings, when ``bearings.names`` is absent, keep their positions).
    """
    params = {k: v for k, v in params.items()
              if k not in ROS_BUILTIN_PARAMETERS and not k.startswith("qos_overrides.")
              and not k.startswith(FREQUENCIES_PREFIX + ".")}
    names = params.get("bearings.names", list(GLOBAL_SPECS[-1].default))
    names = _check(_schema_spec("bearings.names"), "bearings.names", names)
    vals = {k: validate_parameter(k, v, names) for k, v in params.items()}

    def get(name: str) -> Any:
        if name in vals:
            return vals[name]
        default = _schema_spec(name).default
        return tuple(default) if isinstance(default, list) else default

    defaults = {b.name: b for b in _default_bearings()}
    bearings = []
    for n in names:
        kw = {}
        for s in BEARING_SPECS:
            key = f"bearings.{n}.{s.name}"
            if key in vals:
                kw[s.name] = vals[key]
            elif s.default is None and (n not in defaults or "bearings.names" in vals):
                raise ConfigError(f"parameter '{key}' is missing: every bearing in "
                                  f"bearings.names needs one, {s.allowed()}")
            elif n in defaults:
                kw[s.name] = getattr(defaults[n], s.name)
            else:
                kw[s.name] = s.default
        kw["faults"] = _bearing_faults(vals, n, kw["ball_count"])
        b = BearingConfig(name=n, **kw)
        _check_bearing(b)
        bearings.append(b)

    def section(cls, prefix):
        return cls(**{f.name: get(f"{prefix}.{f.name}") for f in fields(cls)})

    cfg = SpindleConfig(
        speed_rpm=get("speed_rpm"),
        rotor=section(RotorConfig, "rotor"),
        bearings=tuple(bearings),
        model=section(ModelOptions, "model"),
        simulation=section(SimulationConfig, "simulation"),
        faults=section(FaultSettings, "faults"),
        twin=TwinConfig(**{n: get(n) for n in _TWIN}),
        sensors=_accelerometers(vals, names),
    )
    for a in cfg.sensors:
        _check_sensor_step(a, cfg.simulation.step)
    if cfg.model.coupling == "diagonal" and cfg.model.contact_model == "nonlinear":
        raise ConfigError("parameter 'model.coupling' = 'diagonal': needs "
                          "model.contact_model = quasi_linear (the nonlinear ball forces have "
                          "no diagonal variant)")
    positions = [b.position for b in bearings]
    if len(bearings) < 2 or max(positions) - min(positions) <= 0.0:
        raise ConfigError("parameter 'bearings.names' = "
                          f"{list(names)!r}: need at least two bearings at different positions "
                          "to carry a rigid rotor")
    return cfg


def _rk4_resolves(f_h: float, zeta: float, h: float) -> bool:
    """Whether the RK4 step h (s) is stable for the housing resonator of f_h (Hz) and ζ_h:
    |R(λh)| < 1 for both eigenvalues λ = ω_h (−ζ_h ± √(ζ_h² − 1)), R(z) = Σ_{i≤4} z^i/i!."""
    root = cmath.sqrt(zeta * zeta - 1.0)
    return all(abs(1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24) < 1.0
               for z in (2.0 * math.pi * f_h * h * (-zeta + root),
                         2.0 * math.pi * f_h * h * (-zeta - root)))


def _check_sensor_step(a: AccelerometerConfig, h: float) -> None:
    """ConfigError, with the highest resonance the step resolves, for a housing the
    integrator step h (s) cannot follow (its output would grow without bound)."""
    if _rk4_resolves(a.natural_frequency, a.damping_ratio, h):
        return
    lo, hi = 0.0, a.natural_frequency
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _rk4_resolves(mid, a.damping_ratio, h) else (lo, mid)
    raise ConfigError(f"parameter '{SENSOR_PREFIX}.{a.name}.natural_frequency' = "
                      f"{a.natural_frequency!r}: with damping_ratio {a.damping_ratio:g} the RK4 "
                      f"step {h:.4g} s (simulation.sample_rate × steps_per_sample) resolves at "
                      f"most {lo:.5g} Hz")


def _check_bearing(b: BearingConfig) -> None:
    key = f"bearings.{b.name}"
    so = b.inner_groove_radius + b.outer_groove_radius - b.ball_diameter
    if so <= 0.0:
        raise ConfigError(f"parameter '{key}.outer_groove_radius' = {b.outer_groove_radius!r}: "
                          f"r_i + r_o must exceed the ball diameter {b.ball_diameter!r} m "
                          "(total curvature B > 0)")
    for groove in ("inner_groove_radius", "outer_groove_radius"):
        radius = getattr(b, groove)
        if radius < MIN_CONFORMITY * b.ball_diameter:
            raise ConfigError(f"parameter '{key}.{groove}' = {radius!r}: must be at least "
                              f"{MIN_CONFORMITY}·D_b = {MIN_CONFORMITY * b.ball_diameter:.6g} m "
                              "(groove conformity r/D_b; real bearings have 0.51-0.54, and a "
                              "groove that hugs the ball has no Hertz point contact)")
    if b.pitch_diameter <= b.ball_diameter:
        raise ConfigError(f"parameter '{key}.pitch_diameter' = {b.pitch_diameter!r}: must "
                          f"exceed the ball diameter {b.ball_diameter!r} m")
    if b.diametral_clearance > 0.0:
        if b.contact_angle_deg != 0.0:
            raise ConfigError(f"parameter '{key}.contact_angle_deg' = {b.contact_angle_deg!r}: "
                              "must be 0 when diametral_clearance sets the free contact angle")
        if b.diametral_clearance >= 4.0 * so:
            raise ConfigError(f"parameter '{key}.diametral_clearance' = "
                              f"{b.diametral_clearance!r}: must be below 4·S_o = {4 * so:g} m")


# --- files and overrides ---------------------------------------------------------------------
def read_params_file(path: str | os.PathLike, node_name: str = NODE_NAME) -> dict[str, Any]:
    """The flat parameters of ``node_name`` (default the twin) in a ROS 2 params file."""
    return schema.read_params_file(path, node_name)


def params_from_document(doc: Any, where: str, node_name: str = NODE_NAME) -> dict[str, Any]:
    return schema.params_from_document(doc, where, node_name)


def load_config(path: str | os.PathLike | None = None,
                overrides: Iterable[str] = ()) -> SpindleConfig:
    """Read a params file (None: the embedded default) and apply ``NAME:=VALUE`` overrides."""
    flat = read_params_file(path) if path is not None else {}
    for text in overrides:
        name, value = parse_override(text)
        flat[name] = value
    return parse_parameters(flat)


def to_parameters(cfg: SpindleConfig) -> dict[str, Any]:
    """The flat parameters that reproduce ``cfg`` (lists for vectors; the fault parameters only
    of a bearing that has a fault)."""
    flat: dict[str, Any] = {"speed_rpm": cfg.speed_rpm}
    for prefix in _SECTIONS:
        sec = getattr(cfg, prefix)
        for f in fields(sec):
            v = getattr(sec, f.name)
            flat[f"{prefix}.{f.name}"] = list(v) if isinstance(v, tuple) else v
    for n in _TWIN:
        flat[n] = getattr(cfg.twin, n)
    flat["bearings.names"] = [b.name for b in cfg.bearings]
    for b in cfg.bearings:
        for f in fields(b):
            if f.name not in ("name", "faults"):
                flat[f"bearings.{b.name}.{f.name}"] = getattr(b, f.name)
        if b.faults != BearingFaults():  # a healthy bearing's parameters are the defaults
            flat.update(fault_parameters(b.name, b.faults))
    flat[SENSOR_NAMES_SPEC.name] = [a.name for a in cfg.sensors]
    for a in cfg.sensors:
        for f in fields(a):
            if f.name != "name":
                flat[f"{SENSOR_PREFIX}.{a.name}.{f.name}"] = getattr(a, f.name)
    return flat


def to_yaml(cfg: SpindleConfig, node_name: str = NODE_NAME,
            frequencies: Mapping[str, Mapping[str, float]] | None = None) -> str:
    """``cfg`` as a ROS 2 parameters file (what the node publishes on ``spindle_config``), with
    the bearings' characteristic ``frequencies`` ({bearing: {key: value}}, keys
    :data:`FREQUENCY_KEYS`) under ``characteristic_frequencies`` if given: derived values for
    subscribers, ignored when the file is read back."""
    flat = to_parameters(cfg)
    for bearing, values in (frequencies or {}).items():
        flat.update({f"{FREQUENCIES_PREFIX}.{bearing}.{k}": float(values[k])
                     for k in FREQUENCY_KEYS})
    return schema.dump_yaml({node_name: {"ros__parameters": unflatten(flat)}})


def frequencies_from_yaml(text: str, node_name: str = NODE_NAME) -> dict[str, dict[str, float]]:
    """The ``characteristic_frequencies`` of a :func:`to_yaml` text ({bearing: {key: value}},
    keys :data:`FREQUENCY_KEYS`; {} if it has none). ConfigError if the text is not one, or a
    bearing's entry lacks a key or has a value that is not a number."""
    try:
        doc = load_yaml(text)
    except yaml.YAMLError as e:
        raise ConfigError(f"configuration text is not valid YAML: {schema.yaml_reason(e)}") \
            from None
    flat = params_from_document(doc, "configuration text", node_name)
    out: dict[str, dict[str, float]] = {}
    for name, value in flat.items():
        if name.startswith(FREQUENCIES_PREFIX + "."):
            bearing, _, key = name[len(FREQUENCIES_PREFIX) + 1:].rpartition(".")
            if key in FREQUENCY_KEYS:
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise ConfigError(f"configuration text: '{name}' = {value!r:.40}: must be "
                                      "a number")
                out.setdefault(bearing, {})[key] = float(value)
    for bearing, block in out.items():
        missing = [k for k in FREQUENCY_KEYS if k not in block]
        if missing:
            raise ConfigError(f"configuration text: '{FREQUENCIES_PREFIX}.{bearing}' lacks "
                              f"{', '.join(missing)}")
    return out


def config_from_yaml(text: str, node_name: str = NODE_NAME) -> SpindleConfig:
    """Inverse of :func:`to_yaml` (e.g. a recorded ``spindle_config`` message)."""
    try:
        doc = load_yaml(text)
    except yaml.YAMLError as e:
        raise ConfigError(f"configuration text is not valid YAML: {schema.yaml_reason(e)}") \
            from None
    return parse_parameters(params_from_document(doc, "configuration text", node_name))


#: where the shipped configurations are installed, below an install prefix
SHIPPED_SHARE = os.path.join("share", "rotor_bearing_sim", "config")
_SOURCE_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def shipped_config_dirs() -> list[str]:
    """Where the shipped configurations may be, in the order they are looked up: the ament
    index share directory (colcon or apt install), the source tree's ``config/`` (editable
    install or checkout: the tree holding this package and its ``package.xml``), then
    ``<prefix>/share/rotor_bearing_sim/config`` of the install scheme (a pip wheel or sdist
    into a venv or the system) and of the user scheme (``pip install --user``)."""
    dirs = []
    try:
        from ament_index_python.packages import get_package_share_directory

        dirs.append(os.path.join(get_package_share_directory("rotor_bearing_sim"), "config"))
    except Exception:  # noqa: BLE001 - ament index absent or package not installed by colcon
        pass
    if os.path.isfile(os.path.join(_SOURCE_ROOT, "package.xml")):
        dirs.append(os.path.join(_SOURCE_ROOT, "config"))
    for scheme in (sysconfig.get_default_scheme(), sysconfig.get_preferred_scheme("user")):
        dirs.append(os.path.join(sysconfig.get_path("data", scheme), SHIPPED_SHARE))
    return list(dict.fromkeys(dirs))


def shipped_names() -> list[str]:
    """Names of the shipped configurations (``grinding_spindle``, ...), from the first
    directory of :func:`shipped_config_dirs` that holds any."""
    for d in shipped_config_dirs():
        names = sorted(f[:-5] for f in os.listdir(d) if f.endswith(".yaml")) \
            if os.path.isdir(d) else []
        if names:
            return names
    return []


def shipped_config(name: str) -> str:
    """Path of a configuration shipped with the package, by name (``grinding_spindle.yaml``
    or ``grinding_spindle``), wherever it was installed (:func:`shipped_config_dirs`)."""
    file = name if name.endswith(".yaml") else f"{name}.yaml"
    candidates = [os.path.join(d, file) for d in shipped_config_dirs()]
    if os.path.basename(file) == file:
        for c in candidates:
            if os.path.isfile(c):
                return c
    raise ConfigError(f"no shipped configuration '{name}' (the shipped ones are "
                      f"{', '.join(shipped_names()) or 'not installed'}; looked in "
                      f"{', '.join(shipped_config_dirs())})")
