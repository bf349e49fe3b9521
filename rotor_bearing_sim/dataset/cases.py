"""A study's cases: the grid of ``vary`` × the ``random`` draws, each a full, validated
configuration, and the labels of its faults."""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import (
    SPALL_PARTS,
    BearingConfig,
    ConfigError,
    SpindleConfig,
    parse_parameters,
)
from ..model.kernel import spall_extent
from .study import SEED_PARAMETER, Study, StudyError

#: the spalls and distributed faults a label names, in the order of BearingFaults
FAULT_KINDS = SPALL_PARTS + ("outer_waviness", "inner_waviness", "ball_diameters")
HEALTHY = "healthy"


@dataclass(frozen=True)
class Case:
    """Case ``index`` of a study, named ``id``; ``varied`` holds the values of its grid point
    and draw (dotted parameter names), ``config`` its whole configuration."""

    index: int
    id: str
    varied: dict[str, Any]
    config: SpindleConfig


def case_id(index: int) -> str:
    return f"case_{index:05d}"


def case_seed(study_seed: int, index: int) -> int:
    """``faults.seed`` of case ``index``: drawn from the study seed and the index only, so a
    case's noise and random faults do not depend on which worker runs it."""
    return int(np.random.SeedSequence([study_seed, index]).generate_state(1)[0] >> 1)


def _draws(study: Study) -> list[dict[str, Any]]:
    r = study.random
    if not r.ranges:
        return [{}]
    rng = np.random.default_rng(r.seed)
    u = rng.random((r.count, len(r.ranges)))
    out = []
    for row in u:
        draw: dict[str, Any] = {}
        for x, (name, (low, high)) in zip(row, r.ranges.items()):
            integer = isinstance(low, int)
            draw[name] = (min(high, low + int(math.floor(x * (high - low + 1)))) if integer
                          else float(low + x * (high - low)))
        out.append(draw)
    return out


def _plain(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def expand(study: Study, where: str = "study") -> list[Case]:
    """Every case of ``study``, in a fixed order (the grid in the order of ``vary``, the last
    key fastest, each point with every draw). Each configuration is built and validated here,
    before any case runs; StudyError names the first case that is not a valid configuration."""
    names = list(study.vary)
    draws = _draws(study)
    cases: list[Case] = []
    for point in itertools.product(*study.vary.values()):
        for draw in draws:
            index = len(cases)
            varied = {**dict(zip(names, point)), **draw}
            flat = {**study.base, **study.fixed, **varied}
            if SEED_PARAMETER not in flat:
                flat[SEED_PARAMETER] = case_seed(study.seed, index)
            try:
                cfg = parse_parameters({k: _plain(v) for k, v in flat.items()})
            except ConfigError as e:
                shown = ", ".join(f"{k}={_plain(v)!r}" for k, v in varied.items())
                raise StudyError(f"{where}: case {index}{' (' + shown + ')' if shown else ''}: "
                                 f"{e}") from None
            if "stiffness" in study.signals and cfg.twin.stiffness_decimation == 0:
                raise StudyError(f"{where}: signals: stiffness needs stiffness_decimation > 0 "
                                 f"(case {index}: K^cg of every n-th sample)")
            cases.append(Case(index, case_id(index), varied, cfg))
    return cases


def _kinds(b: BearingConfig) -> list[str]:
    f = b.faults
    kinds = [s for s in SPALL_PARTS if getattr(f, s).active]
    kinds += [w for w in ("outer_waviness", "inner_waviness")
              if any(a != 0.0 for a in getattr(f, w).amplitudes)]
    if any(d != 0.0 for d in f.ball_diameter_deviations) or f.ball_diameter_std > 0.0:
        kinds.append("ball_diameters")
    return kinds


def labels(cfg: SpindleConfig) -> dict[str, Any]:
    """The labels of a case's faults (cage slip is not a fault): ``fault`` the kinds of
    :data:`FAULT_KINDS` present, joined by '+' ('healthy' if none); ``fault_bearing`` the
    bearings that have them ('+'-joined, '' if none); ``fault_width`` and ``fault_depth`` (m)
    of the first spall (NaN without), ``fault_effective_depth`` (m) the depth its ball
    reaches."""
    kinds: list[str] = []
    bearings = []
    spall = None
    for b in cfg.bearings:
        found = _kinds(b)
        if found:
            bearings.append(b.name)
            kinds += [k for k in found if k not in kinds]
        for s in SPALL_PARTS:
            if spall is None and getattr(b.faults, s).active:
                spall = (getattr(b.faults, s), b.ball_diameter)
    width, depth = (spall[0].width, spall[0].depth) if spall else (math.nan, math.nan)
    return {"fault": "+".join(kinds) or HEALTHY, "fault_bearing": "+".join(bearings),
            "fault_width": width, "fault_depth": depth,
            "fault_effective_depth": (spall_extent(width, 0.0, 0.0, depth, spall[1], 0.0)[1]
                                      if spall else math.nan)}
