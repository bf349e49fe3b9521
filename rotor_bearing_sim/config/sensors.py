"""Housing accelerometers (docs/conventions.md, "Faults and sensors"): their frozen dataclass,
their parameters ``sensors.accelerometers.<name>.<field>`` and their parsing from flat
parameters."""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, replace
from typing import Any, Mapping, Sequence

from ..schema import ConfigError, ParamSpec

_P = ParamSpec
SENSOR_DIRECTIONS = ("x", "y", "z")
SENSOR_PREFIX = "sensors.accelerometers"


@dataclass(frozen=True)
class AccelerometerConfig:
    """One housing accelerometer (docs/conventions.md, "Faults and sensors"): on the housing of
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


def _rk4_resolves(f_h: float, zeta: float, h: float) -> bool:
    """Whether the RK4 step h (s) is stable for the housing resonator of f_h (Hz) and ζ_h:
    |R(λh)| < 1 for both eigenvalues λ = ω_h (−ζ_h ± √(ζ_h² − 1)), R(z) = Σ_{i≤4} z^i/i!."""
    root = cmath.sqrt(zeta * zeta - 1.0)
    return all(abs(1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24) < 1.0
               for z in (2.0 * math.pi * f_h * h * (-zeta + root),
                         2.0 * math.pi * f_h * h * (-zeta - root)))


def check_sensor_step(a: AccelerometerConfig, h: float) -> None:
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


def sensor_field_spec(name: str) -> ParamSpec | None:
    """The spec of a ``sensors.accelerometers.<sensor>.<field>`` name (any sensor)."""
    prefix, _, rest = name.partition(SENSOR_PREFIX + ".")
    sensor, _, fld = rest.rpartition(".")
    if prefix or not sensor:
        return None
    return next((replace(s, name=name) for s in SENSOR_SPECS if s.name == fld), None)


def accelerometers(vals: Mapping[str, Any], bearing_names: Sequence[str]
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

