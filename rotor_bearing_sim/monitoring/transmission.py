"""Faults transmitted between bearings: a bearing's impacts reach the other bearings' housings
through the shaft, so a spall on one bearing also shows, weaker, on its neighbour of the same
geometry. The one rule, used live (:class:`~.monitor.Monitor`) and offline
(:func:`rotor_bearing_sim.envelope_analysis.analyse`).

A fault seen on a bearing whose vibration in the demodulated band (the RMS of the band-passed
signal of its deciding sensor, not the fault's level above the floor: a transmitted copy is as
clear as the source, only weaker) is at least :data:`TRANSMITTED_DB` below that of another
bearing of the same fault frequencies showing the same fault is taken as transmitted from the
strongest such bearing: its status is at most WARN and says from where. The sensors are
assumed of one kind and mounting, so that their levels compare.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Mapping

from .analysis import Analysis
from .assessment import ERROR, WARN, Assessment
from .faults import FaultFrequencies

__all__ = ["TRANSMITTED_DB", "Transmission", "band_level_db", "capped", "transmissions"]

#: a fault seen with a band-passed vibration this much (dB) below that of another bearing with
#: the same fault frequencies and fault is taken as transmitted from that one
TRANSMITTED_DB = 6.0


@dataclass(frozen=True)
class Transmission:
    """The ``source`` bearing of a transmitted fault and how much weaker (dB) it is here."""

    source: str
    weaker_db: float

    @property
    def note(self) -> str:
        return (f"{self.weaker_db:.0f} dB weaker than at {self.source}: likely transmitted "
                f"from {self.source}")


def band_level_db(analysis: Analysis) -> float:
    """The band-passed signal's RMS in dB re 1 unit of the signal (−inf for 0)."""
    rms = analysis.band_passed.rms
    return 20.0 * math.log10(rms) if rms > 0.0 else -math.inf


def transmissions(deciding: Mapping[str, tuple[Analysis, FaultFrequencies]]
                  ) -> dict[str, Transmission]:
    """For each bearing (name → the analysis of its deciding sensor and its frequencies) whose
    fault is likely transmitted from another: that source and how much weaker."""
    faulty = {b: (a, f, band_level_db(a)) for b, (a, f) in deciding.items()
              if a.assessment.status in (WARN, ERROR) and a.assessment.fault}
    out = {}
    for b, (a, freqs, mine) in faulty.items():
        sources = [(level, o) for o, (other, f, level) in faulty.items()
                   if o != b and other.assessment.fault == a.assessment.fault and f == freqs
                   and level >= mine + TRANSMITTED_DB]
        if sources:
            level, source = max(sources)
            out[b] = Transmission(source, level - mine)
    return out


def capped(assessment: Assessment, transmission: Transmission) -> Assessment:
    """``assessment`` of a transmitted fault: at most WARN, the reason naming the source."""
    status = WARN if assessment.status == ERROR else assessment.status
    return replace(assessment, status=status,
                   reason=f"{assessment.reason}, {transmission.note}")
