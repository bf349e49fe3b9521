"""One bearing's signal analysed as a monitor does it: indicators of the raw and the
band-passed signal, the demodulation band chosen by the Fast Kurtogram, the fault levels in
the squared envelope spectrum and the status. The same settings for every record."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from numpy.typing import ArrayLike

from ..frequencies import CharacteristicFrequencies
from ..signals import as_signal, check_rate
from .assessment import Assessment, Thresholds, assess
from .envelope import EnvelopeSpectrum, band_pass, cepstral_prewhitening, envelope_spectrum
from .faults import FaultLevel, fault_bands, fault_levels
from .indicators import Indicators, indicators
from .kurtogram import Kurtogram, fast_kurtogram

__all__ = ["Analysis", "Settings", "analyse", "highest_band_hz"]


@dataclass(frozen=True)
class Settings:
    """``nlevel`` of the kurtogram (lowered to log2 N − 7 for short signals); ``prewhiten``
    cepstrally before the kurtogram and the envelope (on by default: it flattens the discrete
    lines, e.g. shaft harmonics and the ball-pass comb of a healthy bearing's varying
    compliance, whose neighbours would beat at BPFO in the envelope); ``tolerance`` of a band's
    peak (relative, covers slip); ``harmonics`` per fault; ``thresholds`` of the status."""

    nlevel: int = 6
    prewhiten: bool = True
    tolerance: float = 0.02
    harmonics: int = 3
    thresholds: Thresholds = field(default_factory=Thresholds)


@dataclass(frozen=True)
class Analysis:
    """``raw`` and ``band_passed`` indicators (unit of x), the ``kurtogram`` whose best band
    was demodulated, the envelope ``spectrum``, the ``levels`` per fault key of FAULTS and the
    ``assessment``."""

    raw: Indicators
    band_passed: Indicators
    kurtogram: Kurtogram
    spectrum: EnvelopeSpectrum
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
    levels = fault_levels(spectrum.f, spectrum.S, freqs, settings.tolerance, settings.harmonics)
    return Analysis(indicators(a), indicators(band_pass(a, fs, spectrum.band)), kurtogram,
                    spectrum, levels, assess(levels, settings.thresholds))
