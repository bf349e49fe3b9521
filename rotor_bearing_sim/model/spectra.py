"""Spectra of sampled signals as the paper computes them (Section 3.4: "zero meaned and windowed
using Hanning window"), peak lists, characteristic lines (shaft, cage, ball pass, sidebands) and
peak labelling. The lines of a configured spindle are ``studies.spindle_lines``.

Plain functions over arrays in the style of :mod:`scipy.signal`. A signal ``x`` is a 1-D array of
uniformly spaced samples at ``sample_rate`` (Hz); amplitudes carry the unit of ``x``.

Single-sided amplitude spectrum with the Hann window w (periodic, length N):

    A_k = c_k |Σ_n w_n (x_n − x̄) e^{−2πi kn/N}| / Σ_n w_n,   c_0 = c_{N/2} = 1, else c_k = 2,

so that a sine of amplitude A centred on a bin shows A. Between bins the Hann window loses up
to 15 % (scalloping); :func:`find_peaks` undoes that with the Hann interpolation below.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from ..signals import as_signal, check_rate

__all__ = ["Peak", "amplitude_spectrum", "characteristic_lines", "decibels", "find_peaks",
           "label_peaks", "line_family", "spectrogram", "uniform_sample_rate"]


def _check_signal(x: ArrayLike, sample_rate: float, minimum: int = 2) -> np.ndarray:
    check_rate("sample_rate", sample_rate)
    return as_signal(x, minimum)


def _amplitudes(frames: np.ndarray) -> np.ndarray:
    """Single-sided Hann amplitude spectrum of each row of ``frames`` (rows × N)."""
    n = frames.shape[-1]
    w = signal.get_window("hann", n)  # periodic: exactly 3 bins for a tone on a bin
    spec = np.abs(np.fft.rfft((frames - frames.mean(axis=-1, keepdims=True)) * w, axis=-1))
    spec *= 2.0 / w.sum()
    spec[..., 0] *= 0.5
    if n % 2 == 0:
        spec[..., -1] *= 0.5
    return spec


def amplitude_spectrum(x: ArrayLike, sample_rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-mean, Hann-windowed, single-sided amplitude spectrum of ``x`` (N samples).

    Returns ``(frequencies_hz, amplitudes)``, both of length N//2 + 1; bin spacing (frequency
    resolution) sample_rate/N Hz; amplitudes in the unit of ``x`` (a sine of amplitude A on a
    bin shows A)."""
    x = _check_signal(x, sample_rate)
    return np.fft.rfftfreq(x.size, 1.0 / sample_rate), _amplitudes(x)


def spectrogram(x: ArrayLike, sample_rate: float, segment_length: int | None = None,
                overlap: float = 0.5) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Short-time amplitude spectra of ``x`` with the same scaling as :func:`amplitude_spectrum`.

    ``segment_length`` samples per segment (default: the power of two nearest N/8, at least 16),
    consecutive segments overlapping by the fraction ``overlap`` in [0, 1). Returns
    ``(frequencies_hz (F,), times_s (T,), amplitudes (F, T))``; times are segment centres in s
    from the first sample."""
    x = _check_signal(x, sample_rate, minimum=16)
    if segment_length is None:
        segment_length = max(16, 2 ** int(round(math.log2(x.size / 8.0))))
    segment_length = int(segment_length)
    if not 2 <= segment_length <= x.size:
        raise ValueError(f"segment_length must be in [2, {x.size}] samples, got {segment_length}")
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"overlap must be in [0, 1), got {overlap}")
    hop = max(1, int(round(segment_length * (1.0 - overlap))))
    frames = np.lib.stride_tricks.sliding_window_view(x, segment_length)[::hop]
    times = (np.arange(len(frames)) * hop + 0.5 * (segment_length - 1)) / sample_rate
    return np.fft.rfftfreq(segment_length, 1.0 / sample_rate), times, _amplitudes(frames).T


def decibels(values: ArrayLike, reference: float, power: bool = False,
             floor_db: float = -300.0) -> np.ndarray:
    """``values`` in dB re ``reference`` (> 0, same unit): 20 log10(v/ref) for amplitudes,
    10 log10(v/ref) for ``power`` quantities (power spectra); zeros give ``floor_db``."""
    if not (reference > 0.0 and math.isfinite(reference)):
        raise ValueError(f"reference must be a positive finite number, got {reference!r}")
    ratio = np.asarray(values, dtype=float) / reference
    tiny = 10.0 ** (floor_db / (10.0 if power else 20.0))
    return (10.0 if power else 20.0) * np.log10(np.maximum(ratio, tiny))


def uniform_sample_rate(t: ArrayLike, tolerance: float = 0.5) -> float:
    """Sample rate (Hz) of sample times ``t`` (s, increasing) = 1/median step. Raises ValueError
    naming the first gap if a step differs from the median by more than ``tolerance`` of it."""
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        raise ValueError(f"{t.size} sample(s): need at least 2 for a sample rate")
    dt = np.diff(t)
    step = float(np.median(dt))
    if not step > 0.0:
        raise ValueError("sample times do not increase")
    bad = np.flatnonzero(np.abs(dt - step) > tolerance * step)
    if bad.size:
        i = bad[0]
        raise ValueError(f"samples not uniform in time: step {dt[i]:.6g} s at t = {t[i]:.6g} s "
                         f"(median step {step:.6g} s)")
    return 1.0 / step


# --- peaks -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Peak:
    """A spectral peak: ``frequency_hz`` and ``amplitude`` (unit of the signal), refined
    between bins; ``label`` the characteristic line it sits on ('' if none)."""

    frequency_hz: float
    amplitude: float
    label: str = ""

    def as_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "amplitude": self.amplitude,
                "label": self.label}


def _hann_refine(amplitudes: np.ndarray, k: int) -> tuple[float, float]:
    """(offset δ in bins, amplitude) of a tone whose Hann spectrum peaks at bin k.

    For a tone at bin k + δ (0 ≤ δ ≤ ½) the larger neighbour ratio is r = (1 + δ)/(2 − δ), so
    δ = (2r − 1)/(r + 1), and the bin shows A·sinc(δ)/(1 − δ²)."""
    lo = amplitudes[k - 1] if k > 0 else 0.0
    hi = amplitudes[k + 1] if k + 1 < amplitudes.size else 0.0
    side = 1.0 if hi >= lo else -1.0
    r = max(hi, lo) / amplitudes[k]
    delta = min(max((2.0 * r - 1.0) / (r + 1.0), 0.0), 0.5)
    return side * delta, amplitudes[k] * (1.0 - delta ** 2) / np.sinc(delta)


def find_peaks(frequencies_hz: ArrayLike, amplitudes: ArrayLike, *, min_amplitude: float = 0.0,
               rel_height: float = 1e-3, max_peaks: int | None = 20,
               f_min: float = 0.0, f_max: float | None = None) -> list[Peak]:
    """Peaks of an amplitude spectrum from :func:`amplitude_spectrum`, largest first.

    A peak is a local maximum whose amplitude and prominence both reach
    max(``min_amplitude``, ``rel_height`` × the largest amplitude in [``f_min``, ``f_max``] Hz);
    the DC bin is never a peak. Frequency and amplitude are refined between bins for the Hann
    window (a lone tone: amplitude exact, frequency within a small fraction of a bin).
    ``max_peaks`` keeps the largest (None: all). Labels are empty; see :func:`label_peaks`."""
    f = np.asarray(frequencies_hz, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    if f.shape != a.shape or f.ndim != 1 or f.size < 3:
        raise ValueError("frequencies_hz and amplitudes must be 1-D, same length, at least 3")
    band = (f > f_min) & (f > 0.0)
    if f_max is not None:
        band &= f <= f_max
    if not band.any():
        return []
    threshold = max(min_amplitude, rel_height * float(a[band].max()))
    if threshold <= 0.0:
        return []
    idx, _ = signal.find_peaks(a, height=threshold, prominence=threshold)
    idx = idx[band[idx]]
    df = f[1] - f[0]
    peaks = []
    for k in idx:
        delta, amp = _hann_refine(a, int(k))
        peaks.append(Peak(float(f[k] + delta * df), float(amp)))
    peaks.sort(key=lambda p: -p.amplitude)
    return peaks if max_peaks is None else peaks[:max_peaks]


# --- characteristic lines --------------------------------------------------------------------
def characteristic_lines(f_s: float, f_c: float | None = None, f_o: float | None = None,
                         bpfi: float | None = None, bsf: float | None = None, *,
                         harmonics: int = 4, sidebands: int = 2,
                         natural_hz: Mapping[str, float] | None = None,
                         f_max: float | None = None, prefix: str = "") -> dict[str, float]:
    """Named lines (Hz), ascending in frequency: f_s and n·f_s (n ≤ ``harmonics``), f_c, f_o
    (BPFO) and n·f_o, the sidebands f_o ± n·f_s (n ≤ ``sidebands``), bpfi, bsf, and
    ``natural_hz`` as given. Lines ≤ 0 or above ``f_max`` are dropped; ``prefix`` is put before
    the bearing lines' names (to tell bearings of different geometry apart).

    Names: 'f_s', '2f_s', 'f_c', 'f_o', '2f_o', 'f_o-f_s', 'f_o+2f_s', 'bpfi', 'bsf', ..."""
    lines: dict[str, float] = {"f_s": f_s}
    lines.update({f"{n}f_s": n * f_s for n in range(2, harmonics + 1)})
    bearing: dict[str, float] = {}
    if f_c is not None:
        bearing["f_c"] = f_c
    if f_o is not None:
        bearing["f_o"] = f_o
        bearing.update({f"{n}f_o": n * f_o for n in range(2, harmonics + 1)})
        for n in range(1, sidebands + 1):
            m = "" if n == 1 else str(n)
            bearing[f"f_o-{m}f_s"] = f_o - n * f_s
            bearing[f"f_o+{m}f_s"] = f_o + n * f_s
    if bpfi is not None:
        bearing["bpfi"] = bpfi
    if bsf is not None:
        bearing["bsf"] = bsf
    lines.update({prefix + k: v for k, v in bearing.items()})
    lines.update(natural_hz or {})
    keep = {k: float(v) for k, v in lines.items()
            if v > 0.0 and (f_max is None or v <= f_max)}
    return dict(sorted(keep.items(), key=lambda kv: kv[1]))


def line_family(name: str) -> str:
    """The family of a line named by :func:`characteristic_lines` or ``studies.spindle_lines``:
    'shaft' (n·f_s), 'sideband' (f_o ± n·f_s), 'natural' (f_n*) or 'bearing'."""
    base = name.rsplit(".", 1)[-1]
    if base.startswith("f_n"):
        return "natural"
    if "f_o" in base and "f_s" in base:
        return "sideband"
    if base.endswith("f_s"):
        return "shaft"
    return "bearing"


def label_peaks(peaks: Sequence[Peak], lines: Mapping[str, float], tolerance_hz: float
                ) -> list[Peak]:
    """Each peak labelled with the name of the nearest line within ``tolerance_hz`` (e.g. 1.5
    frequency bins), else ''."""
    if not lines:
        return [replace(p, label="") for p in peaks]
    names = list(lines)
    freqs = np.array([lines[n] for n in names])
    out = []
    for p in peaks:
        i = int(np.argmin(np.abs(freqs - p.frequency_hz)))
        out.append(replace(p, label=names[i] if abs(freqs[i] - p.frequency_hz) <= tolerance_hz
                           else ""))
    return out
