"""rotor_bearing_sim.monitoring on the twin: a healthy spindle's bearing loads (the nonlinear
model; their ball-pass comb from the varying compliance is deterministic, not a fault) plus
sensor noise raise no warning at three speeds; its housing accelerometers with cage slip and
noise over 20 seeds warn at most once; the live monitor (no ROS) calls an outer-race spall an
ERROR within its window and two updates, with the default cage slip and without slip."""
import math

import numpy as np
import pytest

from rotor_bearing_sim.config import load_config
from rotor_bearing_sim.model.dynamics import Simulator
from rotor_bearing_sim.monitoring import analyse
from rotor_bearing_sim.monitoring.monitor_config import MonitorConfig
from rotor_bearing_sim.reproduction import fault_runs as runs
from rotor_bearing_sim.reproduction.monitor_runs import monitored


@pytest.mark.parametrize("speed_rpm", [3000.0, 9000.0])
def test_healthy_twin_raises_no_warning(speed_rpm):
    cfg = load_config(None, [f"speed_rpm:={speed_rpm}"])
    fs = cfg.simulation.sample_rate
    sim = Simulator(cfg)
    sim.run(int(0.2 * fs))  # past the start-up transient
    loads = sim.run(int(fs)).bearing_loads
    rng = np.random.default_rng(8)
    for b, bearing in enumerate(sim.rotor.bearings):
        freqs = bearing.frequencies(speed_rpm)
        for direction in (0, 1):  # x, y
            x = loads[:, b, direction] - loads[:, b, direction].mean()
            x = x + rng.normal(0.0, 0.1 * x.std(), x.size)
            result = analyse(x, fs, freqs)
            assert result.assessment.status == "OK", (bearing.name, direction,
                                                      result.assessment.reason)


@pytest.mark.slow
def test_healthy_twin_with_slip_and_noise_over_20_seeds_warns_at_most_once():
    """The default spindle at 1000 rpm with gravity, 1 % cage slip and the housing
    accelerometers' noise, 2-s records (the monitor's window) of 20 seeds: every sensor
    analysed with the default settings, at most one WARN and no ERROR over all of them."""
    statuses = []
    for seed in range(20):
        cfg = load_config(None, [f"faults.seed:={seed}", "bearings.left.faults.cage_slip:=0.01",
                                 "bearings.right.faults.cage_slip:=0.01"])
        fs = cfg.simulation.sample_rate
        sim = Simulator(cfg)
        sim.run(int(0.2 * fs))  # past the start-up transient
        readings = sim.run(int(2.0 * fs)).accelerometers
        freqs = sim.rotor.operating_frequencies(cfg.speed_rpm)
        for j, sensor in enumerate(cfg.sensors):
            result = analyse(readings[:, j], fs, freqs[sensor.bearing])
            statuses.append((seed, sensor.name, result.assessment.status,
                             result.assessment.reason))
    alarms = [s for s in statuses if s[2] != "OK"]
    assert len(alarms) <= 1 and not [s for s in alarms if s[2] == "ERROR"], alarms


def first_error_after_injection(overrides: list[str]) -> tuple[float, list[str]]:
    """The default twin (with ``overrides``) healthy for 3 s, then an outer-race spall on the
    left bearing (1 mm × 20 µm in the load zone, set while running): seconds from the
    injection to the monitor's first ERROR of the left bearing (inf if none within 8 s), and
    the left bearing's statuses after the injection."""
    cfg = load_config(None, overrides)
    inject = 3.0
    faulty = load_config(None, overrides + runs.spall("outer_race"))
    first, seen = math.inf, []
    for t, statuses in monitored(cfg, inject + 8.0, faults={inject: faulty}):
        left = statuses["left"]
        if t > inject and left.level == "ERROR" and math.isinf(first):
            assert left.message.startswith("left: outer race (BPFO"), left.message
            first = t - inject
        if t > inject:
            seen.append(f"{t - inject:.1f} s {left.level} {left.message}")
    return first, seen


@pytest.mark.parametrize("slip", ["default", "off"])
def test_an_outer_race_spall_is_an_error_within_window_and_two_updates(slip):
    """The monitor's defaults (2-s window, 1-s updates): ERROR within 4 s of the spall's
    start, on the default twin (1 % cage slip) and with slip off (strictly periodic impacts,
    which pre-whitening would take away), and ERROR at every update from then on."""
    overrides = [] if slip == "default" else runs.cage_slip(0.0)
    first, seen = first_error_after_injection(overrides)
    window, period = MonitorConfig().window_s, MonitorConfig().update_period
    assert first <= window + 2 * period, (first, seen)
    later = [s for s in seen if float(s.split()[0]) > window + 2 * period]
    assert later and all(" ERROR left: outer race" in s for s in later), seen
