"""Time-domain condition indicators of a vibration signal (Randall & Antoni 2011).

A signal ``x`` is a 1-D array of N uniformly spaced samples; levels carry the unit of ``x``."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..signals import as_signal

__all__ = ["Indicators", "indicators"]


@dataclass(frozen=True)
class Indicators:
    """``rms`` √(mean x²) and ``peak`` max |x| (unit of x); ``crest`` peak/rms and ``kurtosis``
    mean((x − x̄)⁴)/σ⁴ (Pearson's: 3 for Gaussian noise, 1.5 for a sine), dimensionless."""

    rms: float
    peak: float
    crest: float
    kurtosis: float


def indicators(x: ArrayLike) -> Indicators:
    """RMS, peak, crest factor and kurtosis of ``x`` (N,). A zero signal has crest and
    kurtosis 0 (nothing to measure)."""
    a = as_signal(x)
    rms = float(np.sqrt(np.mean(a * a)))
    peak = float(np.max(np.abs(a)))
    if rms == 0.0 or np.ptp(a) == 0.0:
        return Indicators(rms, peak, peak / rms if rms else 0.0, 0.0)
    d = a - a.mean()
    d2 = d * d
    return Indicators(rms, peak, peak / rms, float(np.mean(d2 * d2) / np.mean(d2) ** 2))
