"""The paper reproduction: the studies of ``model.studies`` against the paper's numbers and
statements, and ``spindle_reproduce`` writing its report (short runs only; the full report is
``spindle_reproduce --out DIR``)."""
import math

import numpy as np
import pytest

from rotor_bearing_sim.cli import spindle_reproduce
from rotor_bearing_sim.config import load_config, shipped_config
from rotor_bearing_sim.model import Rotor, modal_analysis, studies
from rotor_bearing_sim.model.spectra import amplitude_spectrum

# the paper's Tables 8-10 (Damro-1), ascending: axial, bounce ×2, rock ×2 (Hz)
TABLE_8 = [431.719, 1012.767, 1012.767, 1561.536, 1561.536]  # full, 0 rpm
TABLE_9 = [431.719, 1012.693, 1012.841, 1560.902, 1562.171]  # full, 1000 rpm
TABLE_10 = [[431.719, 1083.251, 1083.251, 1513.493, 1513.493],  # K_inc, 0 rpm
            [431.719, 1083.251, 1083.251, 1512.785, 1514.201]]  # K_inc, 1000 rpm
TOLERANCE = {"paper": 0.005, "consistent": 0.015}  # issue 2


def grinding():
    return load_config(shipped_config("grinding_spindle.yaml"))


@pytest.fixture(scope="module")
def tables():
    return studies.paper_tables(grinding())


@pytest.mark.parametrize("equation", ["paper", "consistent"])
def test_tables_8_to_10(tables, equation):
    full, diag = tables[(equation, "full")], tables[(equation, "diagonal")]
    assert list(full.speeds_rpm) == [0.0, 1000.0]
    for got, want in ((full.frequencies_hz[0], TABLE_8), (full.frequencies_hz[1], TABLE_9),
                      (diag.frequencies_hz[0], TABLE_10[0]), (diag.frequencies_hz[1], TABLE_10[1])):
        assert np.max(np.abs(got - want) / want) <= TOLERANCE[equation]
    assert full.whirl[1][1:] == ("backward", "forward", "backward", "forward")
    axial, bounce, rock = full.eq68_hz  # Eq 68 is the zero-speed eigenproblem
    assert full.frequencies_hz[0][[0, 1, 3]] == pytest.approx([axial, bounce, rock], rel=1e-9)


def test_signal_period_of_a_distorted_periodic_signal():
    dt, period = 1e-5, 4.3e-3
    t = np.arange(3000) * dt  # 7 periods
    x = np.sin(2 * np.pi * t / period) + 0.3 * np.sin(6 * np.pi * t / period + 1.0)
    assert studies.signal_period(x, dt) == pytest.approx(period, rel=1e-3)
    with pytest.raises(ValueError):
        studies.signal_period(np.ones(100), dt)


def test_fig6_period_is_one_over_f_o():
    """Section 3.2: F_x of the Table 3 bearing at e_y = −0.061 mm repeats at 1/f_o."""
    cfg = load_config(shipped_config("table3_bearing.yaml"))
    bearing = Rotor(cfg).bearings[0]
    omega = 2 * math.pi * cfg.speed_rpm / 60
    assert omega == pytest.approx(400.0)
    rev = studies.bearing_force_over_revolution(bearing, [0, -0.061e-3, 0, 0, 0], omega, n=2048)
    assert rev.t[-1] == pytest.approx(2 * math.pi / omega * (1 - 1 / 2048))
    assert rev.cage_angle == pytest.approx(bearing.cage_ratio * rev.shaft_angle)
    period = studies.signal_period(rev.loads[:, 0], rev.t[1] - rev.t[0])
    f_o = bearing.frequencies(cfg.speed_rpm).bpfo
    assert period * f_o == pytest.approx(1.0, rel=0.01)
    assert period == pytest.approx(0.00433, rel=0.03)  # the paper's reading of its Fig 6
    assert rev.loads[:, 1].max() < -1e3  # the downward displacement loads the outer ring down


def test_line_levels_finds_a_tone_above_the_floor():
    rate, n = 1000.0, 4000
    t = np.arange(n) / rate
    rng = np.random.default_rng(1)
    f, a = amplitude_spectrum(2.0 * np.sin(2 * np.pi * 50.0 * t) + 1e-3 * rng.standard_normal(n),
                              rate)
    lv = studies.line_levels(f, a, {"tone": 50.0, "none": 120.0, "beyond": 800.0}, 0.4, 5.0)
    assert set(lv) == {"tone", "none"}
    assert lv["tone"].amplitude == pytest.approx(2.0, rel=0.01)
    assert lv["tone"].above_floor_db > 60.0
    assert abs(lv["none"].above_floor_db) < 10.0


@pytest.fixture(scope="module")
def responses():
    """Figs 9-11 case, Nb = 5, short: 0.5 s dropped, 2 s analysed (0.5 Hz bins)."""
    cfg = spindle_reproduce.response_config(5, belt=True)
    return cfg, {form: studies.time_varying_stiffness(cfg, 2.0, formulation=form, settle=0.5,
                                                      matrix_rate=256.0)
                 for form in ("time_varying", "standard", "diagonal")}


def level(x, rate, freq):
    f, a = amplitude_spectrum(x, rate)
    return studies.line_levels(f, a, {"line": freq}, 1.5 * (f[1] - f[0]), 3.0)["line"]


def test_f_o_needs_cage_rotation(responses):
    """Figs 9b, 10f: the time-varying formulation shows f_o in y and K35; the standard one
    (balls frozen) is ≥ 40 dB lower there, and keeps f_s."""
    cfg, runs = responses
    kin = Rotor(cfg).bearings[0].frequencies(cfg.speed_rpm)
    tv, std = runs["time_varying"], runs["standard"]
    assert tv.formulation == "time_varying" and std.config.model.cage_rotation is False
    for series in (lambda r: (r.q[:, 1], r.sample_rate),
                   lambda r: (r.stiffness[:, 2, 4], r.matrix_rate)):
        with_cage = level(*series(tv), kin.bpfo)
        frozen = level(*series(std), kin.bpfo)
        assert with_cage.above_floor_db > 20.0
        assert frozen.amplitude <= 0.01 * with_cage.amplitude
        assert level(*series(std), kin.shaft).above_floor_db > 20.0
    # the peak-to-valley of the off-diagonal elements grows with cage rotation (Fig 10d, e)
    for i, j in ((0, 1), (2, 4), (3, 4)):
        assert np.ptp(tv.stiffness[:, i, j]) > 10.0 * np.ptp(std.stiffness[:, i, j])


def test_diagonal_run_records_the_full_stiffness(responses):
    """Fig 11: along the K_inc response the full K^cg of Eq 54 (off-diagonal K35 included)."""
    cfg, runs = responses
    diag = runs["diagonal"]
    assert diag.config.model.coupling == "diagonal"
    assert diag.stiffness.shape == (diag.matrix_t.size, 5, 5)
    assert diag.matrix_rate == pytest.approx(256.0)
    assert np.all(np.abs(diag.stiffness[:, 2, 4]) > 0.0)
    assert diag.q[:, 3] == pytest.approx(0.0, abs=1e-12)  # no tilt: x, y uncoupled from θ


def test_fig8_trends():
    """Section 3.4.1: K_inc raises the bounce and lowers the rock frequency at every preload,
    more so at higher preload; the axial frequency depends on neither coupling nor speed."""
    cfg = grinding()
    preloads, speeds = [10.0, 100.0, 700.0], [0.0, 1000.0]
    full = studies.preload_sweep(cfg, preloads, speeds)
    diag = studies.preload_sweep(cfg, preloads, speeds, coupling="diagonal")
    assert full.bounce_hz.shape == (3, 2, 2) and full.axial_hz.shape == (3, 2)
    assert np.all(diag.bounce_hz > full.bounce_hz)
    assert np.all(diag.rock_hz < full.rock_hz)
    assert diag.axial_hz == pytest.approx(full.axial_hz, rel=1e-12)
    assert full.axial_hz[:, 1] == pytest.approx(full.axial_hz[:, 0], rel=1e-12)
    change = np.abs(diag.bounce_hz - full.bounce_hz)[:, 0, 0]
    assert np.all(np.diff(change) > 0.0)
    assert np.all(np.diff(full.axial_hz[:, 0]) > 0.0)
    # the 100 N point is the configured spindle (100 N preload) at q = 0
    assert full.rock_hz[1, 0] == pytest.approx(modal_analysis(Rotor(cfg), 0.0).frequencies_hz[3:])


def test_campbell_whirl():
    cd = studies.campbell_diagram(grinding(), [0.0, 10000.0])
    assert cd.frequencies_hz.shape == (2, 5)
    assert list(cd.kinds[1]) == ["axial", "lateral", "lateral", "lateral", "lateral"]
    assert list(cd.whirl[1][1:]) == ["backward", "forward", "backward", "forward"]
    assert cd.q[1] < 0.0  # the operating point sags under gravity


def test_critical_speeds_where_a_line_meets_a_mode():
    speeds = np.array([0.0, 5000.0, 10000.0])
    freqs = np.array([[100.0, 200.0, 300.0, 400.0, 500.0]] * 3)
    cd = studies.CampbellDiagram(speeds, freqs, np.zeros((3, 5)), np.full((3, 5), "lateral"),
                                 np.full((3, 5), ""), np.zeros(5), "full")
    got = studies.critical_speeds(cd, 1.0 / 60.0)  # 1× f_s reaches 166.7 Hz at 10 000 rpm
    assert [m for _rpm, m in got] == [0] and got[0][0] == pytest.approx(6000.0)
    assert studies.critical_speeds(cd, 0.001) == []


def test_fig12_axial_frequency_under_the_cutting_force():
    """f^a of Fig 12(b): the axial mode about the equilibrium under 50 N at the nose (Nb = 5,
    70 N preload, 300 rpm), within 2 % of the paper's 279.84 Hz."""
    cfg = spindle_reproduce.response_config(5, belt=False)
    modes = studies.loaded_modes(cfg, spindle_reproduce.CUTTING_FORCE)
    assert modes.kinds[0] == "axial"
    assert modes.frequencies_hz[0] == pytest.approx(spindle_reproduce.FIG12_AXIAL, rel=0.02)
    unloaded = studies.loaded_modes(cfg, [0.0] * 5)
    assert modes.frequencies_hz[0] != pytest.approx(unloaded.frequencies_hz[0], rel=1e-4)


def test_fig7_unbalance_response_lines(tmp_path):
    """Fig 7 / Table 5: the SKF 6002 rotor's y spectrum has all nine Table 5 lines visible and
    f_s dominant; its amplitude is the report's known mismatch (58.5 nm against the paper's
    35 nm: the configuration Table 4 leaves open), held here within a factor of two."""
    sec = spindle_reproduce.item_fig7(str(tmp_path), spindle_reproduce.Progress(1))
    checks = {what: (ours, agrees) for what, _paper, ours, agrees in sec.checks}
    assert checks["Table 5 lines visible"] == ("9 of 9", True)
    dominant = checks["Fig 7 dominant line"][0]
    assert dominant.startswith("f_s, ")
    amplitude_nm = float(dominant.split(", ")[1].split(" nm")[0])
    assert 0.5 * 35.0 <= amplitude_nm <= 2.0 * 35.0
    assert (tmp_path / "fig7.png").stat().st_size > 10000


def test_only_tables_writes_the_report(tmp_path, capsys):
    out = tmp_path / "report"
    assert spindle_reproduce.main(["--out", str(out), "--only", "tables"]) == 0
    text = (out / "REPORT.md").read_text(encoding="utf-8")
    assert "## Tables 8–10" in text and "431.719" in text and "## Fig 6" not in text
    assert "**no**" not in text  # every table check agrees
    assert not list(out.glob("*.png"))
    assert "[1/1] tables" in capsys.readouterr().err


def test_bad_arguments_exit_2(tmp_path, capsys):
    assert spindle_reproduce.main(["--out", str(tmp_path), "--only", "fig99"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("spindle_reproduce: error:") and "fig99" in err
    assert len(err.splitlines()) == 1
    afile = tmp_path / "file"
    afile.write_text("")
    assert spindle_reproduce.main(["--out", str(afile)]) == 2
    assert "not a directory" in capsys.readouterr().err
