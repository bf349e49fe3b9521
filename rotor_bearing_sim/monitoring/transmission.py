"""Faults transmitted between bearings: a bearing's impacts reach the other bearings' housings
through the shaft, so a spall on one bearing also shows, weaker, on its neighbour of the same
geometry. The one rule, used live (:class:`~.monitor.Monitor`) and offline
(:func:`rotor_bearing_sim.envelope_analysis.analyse`).

A fault seen on a bearing is taken as transmitted from another bearing of the same fault
frequencies showing the same fault if its fault line is at least :data:`TRANSMITTED_DB`
weaker there in both bearings' demodulated bands: the line of the squared envelope spectrum
of the raw signal of each one's deciding sensor, band-passed over the band (the bearings'
sensors differ in level from band to band; the line's power, not its level above the floor,
as a transmitted copy is as clear as the source, only weaker; dB of amplitude, the line's
power going as amplitude⁴). Its status is then at most WARN and says from where (the
strongest such source). The sensors are assumed of one kind and mounting.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Mapping, NamedTuple

import numpy as np

from ..frequencies import CharacteristicFrequencies
from .analysis import Analysis
from .assessment import ERROR, WARN, Assessment
from .envelope import band_pass, squared_envelope_spectrum

__all__ = ["TRANSMITTED_DB", "Deciding", "Transmission", "band_level_db", "capped",
           "transmissions"]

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
    return _db(analysis.band_passed.rms)


def _db(rms: float) -> float:
    return 20.0 * math.log10(rms) if rms > 0.0 else -math.inf


class Deciding(NamedTuple):
    """A bearing's deciding sensor: its ``analysis``, its ``signal`` (N,) sampled at ``fs``
    Hz, and the bearing's fault frequencies ``freqs``."""

    analysis: Analysis
    signal: np.ndarray
    fs: float
    freqs: CharacteristicFrequencies


def transmissions(deciding: Mapping[str, Deciding]) -> dict[str, Transmission]:
    """For each bearing (name → its deciding sensor) whose fault is likely transmitted from
    another: that source and how much weaker."""
    faulty = {b: d for b, d in deciding.items()
              if d.analysis.assessment.status in (WARN, ERROR) and d.analysis.assessment.fault}
    out = {}
    for b, d in faulty.items():
        sources = []
        for o, other in faulty.items():
            if (o == b or other.analysis.assessment.fault != d.analysis.assessment.fault
                    or other.freqs != d.freqs or other.fs != d.fs):
                continue
            line = other.analysis.assessment.frequency_hz
            weaker = min(5.0 * math.log10(max(_line(other, band, line), 1e-300)
                                          / max(_line(d, band, line), 1e-300))
                         for band in {other.analysis.band_hz, d.analysis.band_hz})
            if weaker >= TRANSMITTED_DB:
                sources.append((weaker, o))
        if sources:
            weaker, source = max(sources)
            out[b] = Transmission(source, weaker)
    return out


def _line(d: Deciding, band: tuple[float, float], frequency_hz: float) -> float:
    """The largest bin within 2 bins of ``frequency_hz`` of the squared envelope spectrum of
    ``d``'s signal band-passed over ``band`` (Hz), unit⁴."""
    f, s = squared_envelope_spectrum(band_pass(d.signal, d.fs, band), d.fs, band)[:2]
    near = np.abs(f - frequency_hz) <= 2.0 * (f[1] - f[0])
    return float(np.max(s[near])) if np.any(near) else 0.0


def capped(assessment: Assessment, transmission: Transmission) -> Assessment:
    """``assessment`` of a transmitted fault: at most WARN, the reason naming the source."""
    status = WARN if assessment.status == ERROR else assessment.status
    return replace(assessment, status=status,
                   reason=f"{assessment.reason}, {transmission.note}")
