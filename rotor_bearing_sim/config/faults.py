"""Faults of a bearing (docs/conventions.md, "Faults and sensors"): spalls, waviness, ball diameter
deviations and cage slip as frozen dataclasses, their parameters ``bearings.<name>.faults.…``
(all settable while the twin runs) and their parsing from flat parameters."""
from __future__ import annotations

from dataclasses import dataclass, fields, is_dataclass
from typing import Any, Iterator, Mapping

from ..schema import ConfigError, ListSpec, ParamSpec

_P = ParamSpec

SPALL_PROFILES = ("rectangular", "half_sine")


@dataclass(frozen=True)
class Spall:
    """A localized defect (docs/conventions.md, "Faults and sensors"): arc ``width`` (m), ``depth``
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


#: the parts of a bearing that can carry a spall: the Spall fields of BearingFaults, in order
SPALL_PARTS = tuple(f.name for f in fields(BearingFaults) if isinstance(f.default, Spall))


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


def bearing_faults(vals: Mapping[str, Any], bearing: str, ball_count: int,
                   base: BearingFaults = _NO_FAULTS) -> BearingFaults:
    """The validated faults of one bearing from the flat values (absent: those of ``base``)."""
    key = f"bearings.{bearing}.faults"

    def group(cls: type, name: str, default: Any) -> Any:
        return cls(**{f.name: vals.get(f"{key}.{name}.{f.name}", getattr(default, f.name))
                      for f in fields(cls)})

    kw = {}
    for f in fields(BearingFaults):
        default = getattr(base, f.name)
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
    for part in SPALL_PARTS:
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

