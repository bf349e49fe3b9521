"""A study file: which runs make a dataset. YAML with the keys

- ``base``: a ROS 2 parameters file of the spindle (relative to the study file, or the name of a
  shipped configuration; default: the embedded configuration),
- ``duration`` (s, recorded per case), ``settle`` (s simulated and discarded before, default 0),
- ``sample_rate`` (Hz, optional: ``simulation.sample_rate``),
- ``signals``: a list of :data:`SIGNALS` (default ``[accelerometers]``),
- ``analysis``: what the manifest holds of each accelerometer, one of :data:`ANALYSES`:
  ``indicators`` (default: RMS, peak, crest factor, kurtosis; cheap beside the simulation) or
  ``envelope`` (also the condition monitor's whole analysis: the kurtogram's band, the fault
  levels in the squared envelope spectrum and the status; about twice the simulation's time),
- ``fixed``: parameter name → value, applied to every case,
- ``vary``: parameter name → list of values; the lists form a grid,
- ``random``: ``count``, ``seed``, ``ranges`` (parameter name → [low, high]): ``count`` draws,
  each combined with every grid point,
- ``seed``: the study seed (default 0); each case's ``faults.seed`` is derived from it and the
  case's index unless the study sets ``faults.seed`` itself.

Parameter names are the configuration schema's dotted names (:mod:`rotor_bearing_sim.config`).
Every value is checked when the file is read (:func:`read_study`); a bad one raises
:class:`StudyError`, one line naming the field (``vary.speed_rpm[2]``)."""
from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass, field
from typing import Any, Mapping

from ..config import (
    ConfigError,
    read_params_file,
    shipped_config,
    shipped_config_dirs,
    validate_parameter,
)
from ..errors import StudyError
from ..schema import load_params_document

#: the signals a case can record (each a sample array of the twin's topic contract)
SIGNALS = ("accelerometers", "pose", "acceleration", "bearing_loads", "stiffness")
#: the analyses of the accelerometers a study can choose (the first is the default)
ANALYSES = ("indicators", "envelope")
KEYS = ("base", "duration", "settle", "sample_rate", "signals", "analysis", "fixed", "vary",
        "random", "seed")
RANDOM_KEYS = ("count", "seed", "ranges")
#: the most cases a study may expand to unless a larger bound is asked for (``max_cases``:
#: each case's configuration is built and held before the first one runs)
MAX_CASES = 10_000
#: the most cases any study may expand to
CASES_LIMIT = 1_000_000
#: the longest ``settle`` (s): it is simulated and thrown away, case by case
MAX_SETTLE_S = 100.0
SEED_PARAMETER = "faults.seed"
#: the shipped studies' folder, below each shipped configurations' folder
STUDIES = "studies"


@dataclass(frozen=True)
class RandomDraws:
    """``count`` draws with ``seed`` of each parameter uniformly in its range [low, high]
    (integers: every integer of the range equally likely)."""

    count: int = 0
    seed: int = 0
    ranges: dict[str, tuple[Any, Any]] = field(default_factory=dict)


@dataclass(frozen=True)
class Study:
    """A parsed study (see the module docstring); ``base`` is the flat parameters of the base
    file (``base_file`` its path, None for the embedded configuration)."""

    duration: float
    signals: tuple[str, ...] = ("accelerometers",)
    settle: float = 0.0
    base_file: str | None = None
    base: dict[str, Any] = field(default_factory=dict)
    fixed: dict[str, Any] = field(default_factory=dict)
    vary: dict[str, tuple[Any, ...]] = field(default_factory=dict)
    random: RandomDraws = field(default_factory=RandomDraws)
    seed: int = 0
    analysis: str = ANALYSES[0]

    def canonical(self) -> dict[str, Any]:
        """The study as plain data (what decides its cases), for comparing two studies. The
        order of ``vary`` and ``random.ranges`` orders the cases: they are lists of
        [name, values] pairs, which keep it whoever sorts the mappings' keys."""
        plain = asdict(self)
        plain["vary"] = [[name, list(values)] for name, values in self.vary.items()]
        plain["random"]["ranges"] = [[name, list(bounds)]
                                     for name, bounds in self.random.ranges.items()]
        return plain


def _number(where: str, value: Any, low: float = 0.0, low_open: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise StudyError(f"{where} = {value!r}: must be a finite number")
    if value < low or (low_open and value == low):
        raise StudyError(f"{where} = {value!r}: must be {'>' if low_open else '>='} {low:g}")
    return float(value)


def _integer(where: str, value: Any, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise StudyError(f"{where} = {value!r}: must be an integer in [{low}, {high}]")
    return value


def _mapping(where: str, value: Any) -> Mapping[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise StudyError(f"{where}: must be a mapping of parameter names to values, got "
                         f"{value!r:.60}")
    return value


class _Checker:
    """Checks parameter values against the schema, with the bearing names the case will
    have."""

    def __init__(self, where: str, bearing_names: list[str]):
        self.where = where
        self.bearing_names = bearing_names

    def __call__(self, field_name: str, name: str, value: Any) -> Any:
        if name == "bearings.names":
            raise StudyError(f"{self.where}: {field_name}: bearings.names cannot be set by a "
                             "study (give it in the base parameters file)")
        try:
            return validate_parameter(name, value, self.bearing_names)
        except ConfigError as e:
            raise StudyError(f"{self.where}: {field_name}: {e}") from None


def _base(where: str, folder: str, value: Any) -> tuple[str | None, dict[str, Any]]:
    if value is None:
        return None, {}
    if not isinstance(value, str) or not value:
        raise StudyError(f"{where}: base = {value!r}: must be a parameters file or the name of "
                         "a shipped configuration")
    path = os.path.join(folder, value)
    try:
        if not os.path.exists(path):
            path = shipped_config(value)
        return path, read_params_file(path)
    except ConfigError as e:
        raise StudyError(f"{where}: base: {e}") from None


def _random(where: str, value: Any, check: _Checker) -> RandomDraws:
    doc = _mapping(f"{where}: random", value)
    unknown = sorted(set(doc) - set(RANDOM_KEYS))
    if unknown:
        raise StudyError(f"{where}: random.{unknown[0]}: unknown key (the keys are "
                         f"{', '.join(RANDOM_KEYS)})")
    count = _integer(f"{where}: random.count", doc.get("count", 1), 1, CASES_LIMIT)
    seed = _integer(f"{where}: random.seed", doc.get("seed", 0), 0, 2 ** 63 - 1)
    ranges = {}
    for name, bounds in _mapping(f"{where}: random.ranges", doc.get("ranges")).items():
        key = f"random.ranges.{name}"
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise StudyError(f"{where}: {key} = {bounds!r}: must be [low, high]")
        low, high = (check(f"{key}[{i}]", name, v) for i, v in enumerate(bounds))
        if not isinstance(low, (int, float)) or isinstance(low, bool):
            raise StudyError(f"{where}: {key}: only a numeric parameter can be drawn")
        if low > high:
            raise StudyError(f"{where}: {key} = {bounds!r}: low must not exceed high")
        ranges[name] = (low, high)
    if not ranges:
        raise StudyError(f"{where}: random.ranges: must name at least one parameter")
    return RandomDraws(count, seed, ranges)


def parse_study(doc: Any, where: str, folder: str = ".", max_cases: int = MAX_CASES) -> Study:
    """A :class:`Study` from a parsed study document; ``where`` names it in errors, ``folder``
    is where a relative ``base`` file is looked for. StudyError names a bad field, or the
    case count (counted, not expanded) if it exceeds ``max_cases``."""
    if not isinstance(doc, Mapping):
        raise StudyError(f"{where}: must be a mapping with the keys {', '.join(KEYS)}")
    unknown = sorted(str(k) for k in doc if k not in KEYS)
    if unknown:
        raise StudyError(f"{where}: {unknown[0]}: unknown key (the keys are {', '.join(KEYS)})")
    if "duration" not in doc:
        raise StudyError(f"{where}: duration: missing (simulated seconds recorded per case)")
    duration = _number(f"{where}: duration", doc["duration"])
    settle = _number(f"{where}: settle", doc.get("settle", 0.0), low_open=False)
    if settle > MAX_SETTLE_S:
        raise StudyError(f"{where}: settle = {settle:g}: at most {MAX_SETTLE_S:g} s (simulated "
                         "and discarded before each case)")
    base_file, base = _base(where, folder, doc.get("base"))
    signals = doc.get("signals", ["accelerometers"])
    if not isinstance(signals, list) or not signals:
        raise StudyError(f"{where}: signals = {signals!r}: must be a non-empty list of "
                         f"{', '.join(SIGNALS)}")
    for i, s in enumerate(signals):
        if s not in SIGNALS:
            raise StudyError(f"{where}: signals[{i}] = {s!r}: must be one of {', '.join(SIGNALS)}")
    if len(set(signals)) != len(signals):
        raise StudyError(f"{where}: signals = {signals!r}: a signal is listed twice")
    analysis = doc.get("analysis", ANALYSES[0])
    if analysis not in ANALYSES:
        raise StudyError(f"{where}: analysis = {analysis!r}: must be one of {', '.join(ANALYSES)}")
    names = base.get("bearings.names", ["left", "right"])
    check = _Checker(where, list(names) if isinstance(names, list) else [])
    fixed = {name: check(f"fixed.{name}", name, v)
             for name, v in _mapping(f"{where}: fixed", doc.get("fixed")).items()}
    if doc.get("sample_rate") is not None:
        if "simulation.sample_rate" in fixed:
            raise StudyError(f"{where}: sample_rate: also given as fixed.simulation.sample_rate")
        fixed["simulation.sample_rate"] = check("sample_rate", "simulation.sample_rate",
                                                doc["sample_rate"])
    vary = {}
    for name, values in _mapping(f"{where}: vary", doc.get("vary")).items():
        if not isinstance(values, list) or not values:
            raise StudyError(f"{where}: vary.{name} = {values!r}: must be a non-empty list of "
                             "values")
        vary[name] = tuple(check(f"vary.{name}[{i}]", name, v) for i, v in enumerate(values))
    draws = (_random(where, doc["random"], check) if doc.get("random") is not None
             else RandomDraws())
    for key, names_ in (("vary", vary), ("random.ranges", draws.ranges)):
        for name in names_:
            if name in fixed:
                raise StudyError(f"{where}: {key}.{name}: also in fixed")
    for name in draws.ranges:
        if name in vary:
            raise StudyError(f"{where}: random.ranges.{name}: also in vary")
    seed = _integer(f"{where}: seed", doc.get("seed", 0), 0, 2 ** 63 - 1)
    study = Study(duration, tuple(signals), settle, base_file, dict(base), fixed, vary, draws,
                  seed, analysis)
    n = case_count(study)
    if n > max_cases:
        raise StudyError(f"{where}: vary, random.count: {n} cases, more than {max_cases}"
                         + (f" (allow up to {CASES_LIMIT} with --max-cases)"
                            if max_cases < CASES_LIMIT and n <= CASES_LIMIT else ""))
    return study


def case_count(study: Study) -> int:
    """Grid points × random draws (1 each when absent)."""
    n = max(1, study.random.count)
    for values in study.vary.values():
        n *= len(values)
    return n


def read_study(path: str | os.PathLike, max_cases: int = MAX_CASES) -> Study:
    """The study in the YAML file ``path`` (at most ``max_cases`` cases); StudyError (one
    line) if it cannot be read or a field is bad."""
    where = f"study file '{path}'"
    try:
        doc = load_params_document(path, "study file")
    except ConfigError as e:
        raise StudyError(str(e)) from None
    return parse_study(doc, where, os.path.dirname(os.path.abspath(path)), max_cases)


def study_file(name: str) -> str:
    """The study file ``name``: an existing path, else a shipped study of that name
    (``example_study`` or ``example_study.yaml``); StudyError if neither."""
    if os.path.exists(name):
        return name
    file = name if name.endswith(".yaml") else f"{name}.yaml"
    if name and os.path.basename(name) == name:
        for folder in shipped_config_dirs():
            path = os.path.join(folder, STUDIES, file)
            if os.path.isfile(path):
                return path
    raise StudyError(f"study file '{name}': no such file, nor a shipped study "
                     f"({', '.join(shipped_studies()) or 'none installed'})")


def shipped_studies() -> list[str]:
    """Names of the shipped studies (from the first folder that has any)."""
    for folder in shipped_config_dirs():
        d = os.path.join(folder, STUDIES)
        names = sorted(f[:-5] for f in os.listdir(d) if f.endswith(".yaml")) \
            if os.path.isdir(d) else []
        if names:
            return names
    return []
