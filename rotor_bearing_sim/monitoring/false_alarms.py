"""How often a healthy machine's fault band crosses a threshold by chance: the theory behind
the default :class:`~.assessment.Thresholds`.

For Gaussian vibration, the bins of the squared envelope spectrum away from 0 Hz are
exponentially distributed (the squared envelope is a χ²₂ process; a periodogram bin of a
long record is |complex Gaussian|²). A band's level is the largest of its M peak-search bins
over the median of its n floor bins (:func:`.faults.band_bins`). The median is the
k = ⌈n/2⌉-th order statistic: with u = 1 − e^{−m} it is Beta(k, n − k + 1) distributed, and
each peak bin stays below r·m with probability 1 − e^{−r m} = 1 − (1 − u)^r, so

    P(level ≥ L) = 1 − ∫₀¹ (1 − (1 − u)^r)^M β(u; k, n − k + 1) du,   r = 10^(L/10).

It is an upper bound in practice: the Hann window correlates neighbouring bins (fewer
independent ones) and the floor's bins include the peak's. On the twin's healthy
accelerometers (1000 rpm, 1 % slip, 2-s windows) the levels follow it: median 5.5 dB for
BPFO, 2.6 dB for FTF; 4 of 6368 above 12 dB where it allows 7.
"""
from __future__ import annotations

import math

import numpy as np
from scipy import integrate, stats

from ..frequencies import CharacteristicFrequencies
from .analysis import Settings
from .faults import FLOOR_WIDTH, band_bins, fault_bands

__all__ = ["exceedance", "false_alarms_per_window"]


def exceedance(level_db: float, peak_bins: int, floor_bins: int) -> float:
    """P(level ≥ ``level_db``) of one band of Gaussian noise: the largest of ``peak_bins``
    exponential bins over the median of ``floor_bins`` of them (formula above)."""
    r = 10.0 ** (level_db / 10.0)
    k = (floor_bins + 1) // 2
    median = stats.beta(k, floor_bins - k + 1)

    def below(u: float) -> float:
        return median.pdf(u) * (1.0 - (1.0 - u) ** r) ** peak_bins
    lo, hi = median.ppf(1e-12), median.ppf(1.0 - 1e-12)
    return max(0.0, 1.0 - integrate.quad(below, lo, hi, limit=200)[0])


def false_alarms_per_window(level_db: float, freqs: CharacteristicFrequencies, fs: float,
                            window_s: float, settings: Settings = Settings()) -> float:
    """Expected number of faults at or above ``level_db`` in the analysis of one sensor's
    ``window_s`` s at ``fs`` Hz of Gaussian noise: each fault's first band (the one that
    decides), in each envelope spectrum analysed (two with pre-whitening)."""
    f = np.fft.rfftfreq(round(window_s * fs), 1.0 / fs)
    spectra = 2 if settings.prewhiten else 1
    total = 0.0
    for families in fault_bands(freqs, settings.harmonics).values():
        peak, floor = band_bins(f, families[0][0], settings.tolerance, FLOOR_WIDTH)
        total += exceedance(level_db, peak.size, floor.size)
    return spectra * total if math.isfinite(total) else math.inf
