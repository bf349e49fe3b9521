"""The figures' legibility, measured on the drawn figure: names of lines above a spectrum or an
envelope spectrum never overlap one another (however close the lines), the names that do not
fit give way by priority, a kurtogram has its colour bar, and a trace and its spectrum share
one unit."""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.text import Annotation, Text

from rotor_bearing_sim import plots
from rotor_bearing_sim.frequencies import CharacteristicFrequencies
from rotor_bearing_sim.model.spectra import Peak, amplitude_spectrum
from rotor_bearing_sim.monitoring import fast_kurtogram


def _boxes(fig, ax):
    """The window extents of the line names of ``ax`` (its rotated annotations; the peak
    numbers are upright), drawn: the text alone, without its leader."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    return [Text.get_window_extent(a, renderer) for a in ax.texts
            if isinstance(a, Annotation) and a.get_rotation() == 90.0]


def _overlapping(boxes) -> list[tuple[int, int]]:
    return [(i, j) for i in range(len(boxes)) for j in range(i + 1, len(boxes))
            if boxes[i].overlaps(boxes[j])]


def test_spectrum_line_names_do_not_overlap():
    """Lines 0.5 Hz apart on a 1.6 kHz axis (the natural pairs f_n2/f_n3), and clusters of
    harmonics and sidebands: every name drawn stands clear of the others."""
    f = np.linspace(0.0, 1600.0, 16001)
    a = np.full_like(f, 1e-9)
    lines = {"f_c": 7.15, "f_s": 16.67, "2f_s": 33.3, "3f_s": 50.0, "bsf": 55.5, "4f_s": 66.7,
             "f_o-2f_s": 81.1, "f_o-f_s": 97.7, "f_o": 114.4, "f_o+f_s": 131.1,
             "f_o+2f_s": 147.7, "bpfi": 152.3, "f_n2": 1003.2, "f_n3": 1003.6,
             "f_n4": 1546.7, "f_n5": 1548.0}
    fig, ax = plt.subplots(figsize=(13.0, 4.0))
    plots.plot_spectrum(ax, f, a, "y", "m", lines=lines, peaks=[Peak(114.4, 1e-9, "f_o")])
    boxes = _boxes(fig, ax)
    assert len(boxes) == len(lines)
    assert _overlapping(boxes) == []
    plt.close(fig)


def test_names_that_do_not_fit_give_way_by_priority():
    """Forty lines 1 Hz apart on a narrow axis: fewer names than lines, none overlapping, and
    those kept are the highest priorities."""
    fig, ax = plt.subplots(figsize=(3.0, 2.0))
    ax.set_xlim(0.0, 100.0)
    names = [(10.0 + i, f"n{i}", "k", False, i) for i in range(40)]
    plots.name_lines(ax, names)
    boxes = _boxes(fig, ax)
    kept = sorted(int(a.get_text()[1:]) for a in ax.texts)
    assert len(kept) == len(boxes)
    assert 0 < len(boxes) < 40 and _overlapping(boxes) == []
    assert kept == list(range(len(kept)))
    plt.close(fig)


def test_envelope_band_names_do_not_overlap():
    """BPFO 114.45 Hz and 2×BSF 111.08 Hz, 3 Hz apart, and the FTF harmonics: all named, none
    over another."""
    freqs = CharacteristicFrequencies(16.667, 7.153, 114.45, 152.22, 55.54)
    f = np.linspace(0.0, 600.0, 1201)
    fig, ax = plt.subplots(figsize=(10.0, 3.0))
    pad = plots.plot_envelope(ax, f, np.ones_like(f), freqs, name="left_y")
    boxes = _boxes(fig, ax)
    names = {a.get_text() for a in ax.texts}
    assert {"BPFO", "2×BSF", "FTF", "3×FTF"} <= names and len(boxes) == len(names)
    assert _overlapping(boxes) == [] and pad > 0.0
    plt.close(fig)


def test_kurtogram_has_a_colour_bar():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(2 ** 13)
    x[::256] += 8.0  # impacts: a band of high kurtosis
    fig, ax = plt.subplots()
    plots.plot_kurtogram(ax, fast_kurtogram(x, 25600.0, nlevel=4), 25600.0)
    bars = [other for other in fig.axes if other is not ax]
    assert len(bars) == 1 and bars[0].get_ylabel() == "spectral kurtosis"
    plt.close(fig)


def test_trace_and_spectrum_in_one_unit():
    """K_35 = −306 mN/rad + 5 kN/rad sin(2π 114 t) + 60 N/rad sin(2π 16.7 t): the trace varies
    by kN/rad while the spectrum's largest line is 5 kN/rad and its others tens of N/rad;
    trace, mean and spectrum all say kN/rad."""
    rate = 3200.0
    t = np.arange(6400) / rate
    x = -0.306 + 5e3 * np.sin(2 * math.pi * 114.0 * t) + 60.0 * np.sin(2 * math.pi * 16.7 * t)
    f, a = amplitude_spectrum(x, rate)
    fig = plots.analysis_figure(t, x, f, a, name="K_35", unit="N/rad")
    trace, spectrum = fig.axes[0], fig.axes[1]
    assert trace.get_ylabel().endswith("(kN/rad)")
    assert spectrum.get_ylabel().endswith("(kN/rad)")
    assert trace.get_title(loc="left").endswith("kN/rad")
    plt.close(fig)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")
