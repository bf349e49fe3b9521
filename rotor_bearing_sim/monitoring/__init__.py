"""Bearing condition monitoring over arrays (no ROS): time-domain indicators, the Fast
Kurtogram, the squared envelope spectrum, fault bands and their levels, a status.

Modules: ``indicators`` (RMS, peak, crest factor, kurtosis), ``kurtogram`` (Antoni's Fast
Kurtogram), ``envelope`` (pre-whitening, band-pass, squared envelope spectrum), ``faults``
(fault bands of the characteristic frequencies, levels above the local floor), ``assessment``
(OK / WARN / ERROR with a reason), ``analysis`` (all of it for one bearing's signal)."""
from .analysis import Analysis, Settings, analyse, highest_band_hz
from .assessment import Assessment, Thresholds, assess
from .envelope import EnvelopeSpectrum, band_pass, cepstral_prewhitening, envelope_spectrum
from .faults import FAULTS, BandLevel, FaultLevel, fault_bands, fault_levels
from .indicators import Indicators, indicators
from .kurtogram import Kurtogram, fast_kurtogram

__all__ = ["FAULTS", "Analysis", "Assessment", "BandLevel", "EnvelopeSpectrum",
           "FaultLevel", "Indicators", "Kurtogram", "Settings",
           "Thresholds", "analyse", "assess", "band_pass", "cepstral_prewhitening",
           "envelope_spectrum", "fast_kurtogram", "fault_bands", "fault_levels",
           "highest_band_hz", "indicators"]
