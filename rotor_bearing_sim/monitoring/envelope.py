"""Squared envelope spectrum (Randall & Antoni 2011): optional cepstral pre-whitening,
band-pass (the band given or chosen by the Fast Kurtogram), analytic signal, squared envelope,
zero mean, Hann window, power spectrum.

A signal ``x`` is a 1-D array of N samples at ``fs`` Hz in some unit u (e.g. m/s²)."""
from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from ..signals import as_signal, check_rate
from .kurtogram import fast_kurtogram

__all__ = ["EnvelopeSpectrum", "band_pass", "cepstral_prewhitening", "envelope_spectrum",
           "power_spectrum", "squared_envelope_spectrum"]

_ORDER = 4  # of the Butterworth band-pass, applied forwards and backwards (zero phase)


def cepstral_prewhitening(x: ArrayLike) -> np.ndarray:
    """Cepstral pre-whitening (Randall & Antoni 2011): the real cepstrum set to zero at every
    quefrency but zero, i.e. x_w = IFFT(X/|X|) (N,), unit-less. Removes the discrete lines
    (shaft harmonics) and the resonances' shaping, keeps the impulses' timing."""
    a = as_signal(x)
    spectrum = np.fft.rfft(a - a.mean())
    magnitude = np.abs(spectrum)
    floor = np.finfo(float).tiny + 1e-12 * magnitude.max()
    return np.fft.irfft(spectrum / np.maximum(magnitude, floor), n=a.size)


def band_pass(x: ArrayLike, fs: float, band: tuple[float, float]) -> np.ndarray:
    """``x`` (N,) through a zero-phase Butterworth band-pass over ``band`` = (lo, hi) Hz; a band
    from 0 Hz is a low-pass, a band to fs/2 a high-pass, [0, fs/2] is ``x`` itself."""
    a = as_signal(x)
    lo, hi = float(band[0]), float(band[1])
    nyquist = fs / 2.0
    if not 0.0 <= lo < hi <= nyquist * (1.0 + 1e-9):
        raise ValueError(f"band must satisfy 0 <= lo < hi <= fs/2 = {nyquist:g} Hz, got {band}")
    edge = 1e-6 * nyquist
    if lo <= edge and hi >= nyquist - edge:
        return a.copy()
    sos = _butterworth(lo if lo > edge else 0.0, hi if hi < nyquist - edge else 0.0, fs)
    return signal.sosfiltfilt(sos.copy(), a)  # scipy's filter wants it writable


@functools.lru_cache(maxsize=64)
def _butterworth(lo: float, hi: float, fs: float) -> np.ndarray:
    """Second-order sections of the band-pass (lo, hi) Hz at ``fs``: a low-pass if lo is 0, a
    high-pass if hi is 0. Cached: a monitor demodulates the same bands over and over."""
    if lo == 0.0:
        sos = signal.butter(_ORDER, hi, "lowpass", fs=fs, output="sos")
    elif hi == 0.0:
        sos = signal.butter(_ORDER, lo, "highpass", fs=fs, output="sos")
    else:
        sos = signal.butter(_ORDER, (lo, hi), "bandpass", fs=fs, output="sos")
    sos.flags.writeable = False
    return sos


@functools.lru_cache(maxsize=16)
def _hann(n: int) -> np.ndarray:
    """The periodic Hann window of n samples (cached, read-only)."""
    window = signal.get_window("hann", n)
    window.flags.writeable = False
    return window


class EnvelopeSpectrum(NamedTuple):
    """``f`` (N//2+1,) Hz; ``S`` (N//2+1,) power spectrum of the squared envelope, u⁴ (a
    component B cos 2πft of the squared envelope shows B²/2 at f); ``band`` (lo, hi) Hz
    demodulated."""

    f: np.ndarray
    S: np.ndarray
    band: tuple[float, float]


def envelope_spectrum(x: ArrayLike, fs: float, band: tuple[float, float] | None = None,
                      prewhiten: bool = False, nlevel: int = 6, min_bandwidth_hz: float = 0.0,
                      min_frequency_hz: float = 0.0) -> EnvelopeSpectrum:
    """Squared envelope spectrum of ``x`` (N,) sampled at ``fs`` Hz, demodulating ``band``
    (lo, hi) Hz, or with ``band`` None the Fast Kurtogram's best band down to ``nlevel`` (at
    least ``min_bandwidth_hz`` wide, from ``min_frequency_hz`` up); ``prewhiten`` applies
    :func:`cepstral_prewhitening` before both. Frequency resolution fs/N Hz."""
    a = as_signal(x, minimum=16)
    check_rate("fs", fs)
    if prewhiten:
        a = cepstral_prewhitening(a)
    if band is None:
        band = fast_kurtogram(a, fs, nlevel, min_bandwidth_hz, min_frequency_hz).band_hz
    return squared_envelope_spectrum(band_pass(a, fs, band), fs, band)


def squared_envelope_spectrum(band_passed: np.ndarray, fs: float, band: tuple[float, float]
                              ) -> EnvelopeSpectrum:
    """The squared envelope spectrum of a signal already band-passed over ``band`` (lo, hi)
    Hz: the power spectrum of |analytic signal|²."""
    f, s = power_spectrum(np.abs(signal.hilbert(band_passed)) ** 2, fs)
    return EnvelopeSpectrum(f, s, (float(band[0]), float(band[1])))


def power_spectrum(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided power spectrum of ``x`` (N,) sampled at ``fs`` Hz, mean removed, periodic
    Hann window: frequencies (N//2+1,) Hz and power (unit of x squared; a component
    B cos 2πft shows B²/2 at f). What ``scipy.signal.periodogram(x, fs, "hann",
    detrend="constant", scaling="spectrum")`` gives, without its per-call work (it sums the
    window in Python)."""
    window = _hann(x.size)
    s = np.abs(np.fft.rfft((x - x.mean()) * window)) ** 2 / float(np.sum(window)) ** 2
    s[1:x.size - x.size // 2] *= 2.0  # every bin but 0 Hz and (for even N) fs/2
    return np.fft.rfftfreq(x.size, 1.0 / fs), s
