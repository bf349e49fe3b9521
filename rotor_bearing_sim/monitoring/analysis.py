"""One bearing's signal analysed as a monitor does it: indicators of the raw and the
band-passed signal, the demodulation band chosen by the Fast Kurtogram, the fault levels in
the squared envelope spectra of the pre-whitened and of the raw band-passed signal (each fault
at the stronger of the two) and the status. The same settings for every record.

Why both spectra (Randall & Antoni 2011): cepstral pre-whitening removes
discrete lines, which are what strictly periodic impacts (no slip) make, so that it takes
most of such a fault away; the raw band-passed signal keeps them, but also keeps the
deterministic lines a healthy machine makes, which pre-whitening removes. So the raw one
counts only when the band-passed signal is impulsive: its kurtosis above Gaussian noise's 3
by :data:`IMPULSIVE_SIGMAS` standard deviations of the estimate, √(24/N) for N = 2 B T
independent samples of a band B Hz wide over T s (a sum of lines has a kurtosis below 3). A
fault band above the threshold in either spectrum that counts is a fault."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from numpy.typing import ArrayLike

from ..frequencies import CharacteristicFrequencies
from ..signals import as_signal, check_rate
from .assessment import Assessment, Thresholds, assess
from .envelope import (
    EnvelopeSpectrum,
    band_pass,
    cepstral_prewhitening,
    envelope_spectrum,
    squared_envelope_spectrum,
)
from .faults import FaultLevel, fault_bands, fault_levels
from .indicators import Indicators, indicators
from .kurtogram import Kurtogram, fast_kurtogram

__all__ = ["IMPULSIVE_SIGMAS", "Analysis", "Settings", "analyse", "highest_band_hz",
           "impulsive_kurtosis"]

#: the raw band-passed signal's envelope counts from a kurtosis this many standard deviations
#: of the Gaussian estimate above 3 (about 3e-7 by chance)
IMPULSIVE_SIGMAS = 5.0


@dataclass(frozen=True)
class Settings:
    """``nlevel`` of the kurtogram (lowered to log2 N − 7 for short signals); ``prewhiten``
    cepstrally before the kurtogram and the envelope (on by default: it flattens the discrete
    lines, e.g. shaft harmonics and the ball-pass comb of a healthy bearing's varying
    compliance, whose neighbours would beat at BPFO in the envelope), the raw band-passed
    signal's envelope spectrum analysed too (strictly periodic impacts are discrete lines);
    ``tolerance`` of a band's peak (relative, covers slip); ``harmonics`` per fault;
    ``thresholds`` of the status."""

    nlevel: int = 6
    prewhiten: bool = True
    tolerance: float = 0.02
    harmonics: int = 3
    thresholds: Thresholds = field(default_factory=Thresholds)


@dataclass(frozen=True)
class Analysis:
    """``raw`` and ``band_passed`` indicators (unit of x), the ``kurtogram`` whose best band
    was demodulated, the envelope ``spectrum`` (of the pre-whitened signal if
    ``Settings.prewhiten``) and ``raw_spectrum`` (of the raw band-passed signal, None when
    not analysed: without pre-whitening or a band not impulsive), the ``levels`` per fault
    key of FAULTS (each the stronger of the two spectra's) and the ``assessment``."""

    raw: Indicators
    band_passed: Indicators
    kurtogram: Kurtogram
    spectrum: EnvelopeSpectrum
    raw_spectrum: EnvelopeSpectrum | None
    levels: dict[str, FaultLevel]
    assessment: Assessment

    @property
    def band_hz(self) -> tuple[float, float]:
        """The demodulation band (lo, hi), Hz."""
        return self.spectrum.band


def highest_band_hz(freqs: CharacteristicFrequencies, settings: Settings = Settings()) -> float:
    """The highest fault-band centre :func:`analyse` looks at, Hz (3 BPFI + f_s by default)."""
    return max(c for families in fault_bands(freqs, settings.harmonics).values()
               for family in families for c in family)


def analyse(x: ArrayLike, fs: float, freqs: CharacteristicFrequencies,
            settings: Settings = Settings(), kurtogram: Kurtogram | None = None,
            band: tuple[float, float] | None = None) -> Analysis:
    """Analyse ``x`` (N ≥ 256, any unit) sampled at ``fs`` Hz from a bearing of characteristic
    frequencies ``freqs``. The kurtogram's band must lie above the highest fault band and be
    at least as wide (so that the envelope holds every band and the band no line of them):
    ValueError if fs < 4 × that band (no such band below fs/2). ``kurtogram``: demodulate the
    band of this one (e.g. of an earlier window of the same sensor, at the same fs and
    frequencies) instead of computing it; ``band`` (lo, hi) Hz: demodulate that band instead
    (the kurtogram is still reported). ValueError too for a shaft that does not turn
    (f_s = 0: no fault bands)."""
    a = as_signal(x, minimum=256)
    check_rate("fs", fs)
    if not freqs.f_s > 0.0:
        raise ValueError(f"f_s = {freqs.f_s!r} Hz: the shaft is not turning, no fault bands")
    top = highest_band_hz(freqs, settings)
    if fs < 4.0 * top:
        raise ValueError(f"sample rate {fs:g} Hz too low for the fault bands: needs at least "
                         f"4 × {top:.1f} Hz (the highest band) = {4.0 * top:.0f} Hz")
    white = cepstral_prewhitening(a) if settings.prewhiten else a
    if kurtogram is None:
        nlevel = max(1, min(settings.nlevel, int(math.log2(a.size) - 7)))
        kurtogram = fast_kurtogram(white, fs, nlevel, min_bandwidth_hz=top,
                                   min_frequency_hz=top)
    spectrum = envelope_spectrum(white, fs, band=kurtogram.band_hz if band is None else band)
    band_passed = band_pass(a, fs, spectrum.band)
    levels = fault_levels(spectrum.f, spectrum.S, freqs, settings.tolerance, settings.harmonics)
    raw_spectrum = None
    passed = indicators(band_passed)
    if settings.prewhiten and passed.kurtosis > impulsive_kurtosis(spectrum.band, a.size / fs):
        raw_spectrum = squared_envelope_spectrum(band_passed, fs, spectrum.band)
        raw_levels = fault_levels(raw_spectrum.f, raw_spectrum.S, freqs, settings.tolerance,
                                  settings.harmonics)
        levels = {k: max(v, raw_levels[k], key=lambda level: level.level_db)
                  for k, v in levels.items()}
    return Analysis(indicators(a), passed, kurtogram, spectrum, raw_spectrum, levels,
                    assess(levels, settings.thresholds))


def impulsive_kurtosis(band: tuple[float, float], seconds: float) -> float:
    """The kurtosis from which a signal band-passed over ``band`` (Hz) for ``seconds`` s is
    impulsive: 3 + IMPULSIVE_SIGMAS √(24/N), N = 2 (hi − lo) × seconds."""
    n = max(2.0 * (band[1] - band[0]) * seconds, 1.0)
    return 3.0 + IMPULSIVE_SIGMAS * math.sqrt(24.0 / n)
