"""A bearing's status from its fault levels: OK, WARN or ERROR, the suspected fault, its
frequency and level, as one line of text (e.g. ``outer race (BPFO 107.6 Hz) +28 dB``)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from .faults import FAULTS, FaultLevel

__all__ = ["Assessment", "Thresholds", "assess"]

OK, WARN, ERROR = "OK", "WARN", "ERROR"


@dataclass(frozen=True)
class Thresholds:
    """Levels (dB above the local floor of the squared envelope spectrum) from which a fault
    band is a warning and an error. From the distribution of a band's level in Gaussian noise
    (:mod:`.false_alarms`): at the default settings (2-s windows at 25.6 kHz, 2 % tolerance,
    both envelope spectra) a sensor's window has a fault at ≥ 12 dB with probability 8e-3,
    ≥ 15 dB 1.6e-5 and ≥ 20 dB 3e-11, so that 10 minutes of four healthy sensors updated
    every second (2400 windows) expect 0.04 false warnings and no false error."""

    warn_db: float = 15.0
    error_db: float = 20.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.warn_db) and math.isfinite(self.error_db)
                and 0.0 < self.warn_db <= self.error_db):
            raise ValueError(f"thresholds must satisfy 0 < warn_db <= error_db, got "
                             f"warn_db={self.warn_db}, error_db={self.error_db}")


@dataclass(frozen=True)
class Assessment:
    """``status`` OK / WARN / ERROR; ``fault`` the key in FAULTS of the strongest fault (None
    if OK), its ``frequency_hz`` and ``level_db``; ``reason`` one line for an operator."""

    status: str
    fault: str | None
    frequency_hz: float
    level_db: float
    reason: str


def assess(levels: Mapping[str, FaultLevel], thresholds: Thresholds = Thresholds()
           ) -> Assessment:
    """The status of one bearing from :func:`.fault_levels`: the fault of highest level
    decides; WARN from ``thresholds.warn_db``, ERROR from ``thresholds.error_db``."""
    if not levels:
        return Assessment(OK, None, math.nan, 0.0, "no fault band analysed")
    key, worst = max(levels.items(), key=lambda kv: kv[1].level_db)
    part, line = FAULTS[key]
    text = f"{part} ({line} {worst.peak_hz:.1f} Hz) {worst.level_db:+.0f} dB"
    if worst.level_db >= thresholds.error_db:
        return Assessment(ERROR, key, worst.peak_hz, worst.level_db, text)
    if worst.level_db >= thresholds.warn_db:
        return Assessment(WARN, key, worst.peak_hz, worst.level_db, text)
    return Assessment(OK, None, worst.peak_hz, worst.level_db,
                      f"no fault band above {thresholds.warn_db:g} dB (highest: {text})")
