"""Housing accelerometers against the closed form of a single-DOF resonator,
m ẍ + c ẋ + k x = F(t) − F(0): the steady-state response to a harmonic bearing load (the
transfer function ẍ/F = −ω²/(m (ω_h² − ω² + 2iζω_hω)), amplitude and phase) and the free
decay at the damped natural frequency; the defaults, the configuration errors and the noise."""
import math

import numpy as np
import pytest

from rotor_bearing_sim.config import (
    AccelerometerConfig,
    ConfigError,
    config_from_yaml,
    default_accelerometers,
    load_config,
    parse_parameters,
    to_yaml,
)
from rotor_bearing_sim.model.dynamics import Simulator

QUIET = ["rotor.gravity:=[0.0, 0.0, 0.0]", "model.cage_rotation:=false"]


def fundamental(x, t, f):
    """The complex amplitude X of x ≈ Re(X e^{2πift}) + mean, by least squares."""
    w = 2.0 * math.pi * f * t
    basis = np.column_stack([np.cos(w), -np.sin(w), np.ones_like(t)])
    (re, im, _), *_ = np.linalg.lstsq(basis, x, rcond=None)
    return complex(re, im)


def test_harmonic_load_response_is_the_sdof_transfer_function():
    """Unbalance at 6000 rpm loads the bearings at f_s = 100 Hz; housings tuned at 130 Hz (x)
    and 70 Hz (y), either side of it, answer with the transfer function's gain and phase."""
    sensors = (AccelerometerConfig("hx", "left", "x", natural_frequency=130.0,
                                   damping_ratio=0.05, mass=2.0, noise_rms=0.0),
               AccelerometerConfig("hy", "left", "y", natural_frequency=70.0,
                                   damping_ratio=0.1, mass=0.5, noise_rms=0.0))
    cfg = load_config(None, QUIET + ["speed_rpm:=6000.0"])
    sim = Simulator(cfg, accelerometers=sensors)
    fs = cfg.simulation.sample_rate
    sim.run(int(0.6 * fs))  # ≥ 10 time constants 1/(ζ ω_h) of both housings
    s = sim.run(int(0.5 * fs))  # 50 periods
    f_s = 100.0
    w = 2.0 * math.pi * f_s
    for i, sensor in enumerate(sensors):
        d = "xy".index(sensor.direction)
        force = fundamental(s.bearing_loads[:, 0, d], s.t, f_s)
        acc = fundamental(s.accelerometers[:, i], s.t, f_s)
        wh = 2.0 * math.pi * sensor.natural_frequency
        expected = -w * w / (sensor.mass * (wh * wh - w * w + 2j * sensor.damping_ratio * wh * w))
        assert abs(force) > 1.0  # N: the unbalance load is there
        ratio = acc / force
        assert abs(ratio) == pytest.approx(abs(expected), rel=0.01)
        assert math.degrees(abs(np.angle(ratio / expected))) < 1.0


def test_free_decay_is_at_the_damped_natural_frequency():
    """A housing released from x_0 at rest under a constant load rings down as
    x = x_0 e^{−ζωt} (cos ω_d t + ζ/√(1−ζ²) sin ω_d t), ω_d = ω √(1 − ζ²), and reads ẍ: within
    0.5 % of its peak ω² x_0 at the default step, converging at RK4's fourth order."""
    sensor = AccelerometerConfig("h", "right", "y", natural_frequency=4000.0,
                                 damping_ratio=0.05, mass=1.0, noise_rms=0.0)
    w, z, x0 = 2.0 * math.pi * sensor.natural_frequency, sensor.damping_ratio, 1e-6
    wd = w * math.sqrt(1.0 - z * z)
    errors = []
    for steps in (2, 4):
        cfg = load_config(None, QUIET + [
            "rotor.eccentricity_a:=0.0", "rotor.eccentricity_b:=0.0",
            "simulation.initial_state:=zero", f"simulation.steps_per_sample:={steps}"])
        sim = Simulator(cfg, accelerometers=(sensor,))
        sim.housing_state[0] = (x0, 0.0)
        s = sim.run(int(0.004 * cfg.simulation.sample_rate))
        t = s.t - s.t[0]
        decay = np.exp(-z * w * t)
        x = x0 * decay * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
        v = -x0 * w / math.sqrt(1 - z * z) * decay * np.sin(wd * t)
        errors.append(np.max(np.abs(s.accelerometers[:, 0] - (-w * w * x - 2.0 * z * w * v))))
        if steps == 2:
            crossings = np.flatnonzero(np.diff(np.sign(s.accelerometers[:, 0])) != 0)
            period = 2.0 * np.mean(np.diff(s.t[crossings]))
            assert 1.0 / period == pytest.approx(wd / (2.0 * math.pi), rel=0.01)
    assert errors[0] < 5e-3 * w * w * x0
    assert errors[1] < errors[0] / 10.0  # 2⁴ = 16 for a fourth-order method


def test_noise_is_seeded_gaussian_of_the_given_rms():
    sensor = AccelerometerConfig("h", "left", "x", noise_rms=0.2)
    cfg = load_config(None, QUIET + ["rotor.eccentricity_a:=0.0", "rotor.eccentricity_b:=0.0",
                                     "simulation.initial_state:=zero"])

    def reading(seed):
        sim = Simulator(cfg.with_parameters(**{"faults.seed": seed}), accelerometers=(sensor,))
        return sim.run(20000).accelerometers[:, 0]

    a, b = reading(1), reading(2)
    assert np.std(a) == pytest.approx(0.2, rel=0.03)
    assert np.array_equal(a, reading(1)) and not np.array_equal(a, b)


def test_defaults_are_an_x_and_a_y_sensor_per_bearing_in_the_khz_range():
    sensors = parse_parameters({}).sensors
    assert sensors == default_accelerometers(["left", "right"])
    assert [(s.name, s.bearing, s.direction) for s in sensors] == [
        ("left_x", "left", "x"), ("left_y", "left", "y"), ("right_x", "right", "x"),
        ("right_y", "right", "y")]
    fs = load_config().simulation.sample_rate
    assert all(1000.0 <= s.natural_frequency <= fs / 4.0 for s in sensors)


@pytest.mark.parametrize("flat, message", [
    ({"sensors.accelerometers.names": ["a"]},
     "parameter 'sensors.accelerometers.a.bearing' is missing: every sensor in "
     "sensors.accelerometers.names needs one, one of bearings.names ['left', 'right']"),
    ({"sensors.accelerometers.names": ["a"], "sensors.accelerometers.a.bearing": "middle",
      "sensors.accelerometers.a.direction": "x"},
     "parameter 'sensors.accelerometers.a.bearing' = 'middle'"),
    ({"sensors.accelerometers.left_x.direction": "w"},
     "parameter 'sensors.accelerometers.left_x.direction' = 'w': must be one of x, y, z"),
    ({"sensors.accelerometers.left_x.natural_frequency": 0.0},
     "parameter 'sensors.accelerometers.left_x.natural_frequency' = 0.0"),
])
def test_bad_sensor_parameters_are_named(flat, message):
    with pytest.raises(ConfigError) as err:
        parse_parameters(flat)
    assert message in str(err.value)


def test_sensors_of_other_bearings_default_to_their_names_and_round_trip():
    """Without sensors.accelerometers.names every bearing gets <name>_x and <name>_y; given
    sensors survive the params-file round trip (what spindle_config carries)."""
    cfg = parse_parameters({"bearings.names": ["a", "b"], "bearings.a.position": -0.1,
                            "bearings.b.position": 0.1})
    assert [(s.name, s.bearing, s.direction) for s in cfg.sensors] == [
        ("a_x", "a", "x"), ("a_y", "a", "y"), ("b_x", "b", "x"), ("b_y", "b", "y")]
    custom = load_config(None, ["sensors.accelerometers.names:=[ax]",
                                "sensors.accelerometers.ax.bearing:=right",
                                "sensors.accelerometers.ax.direction:=z",
                                "sensors.accelerometers.ax.mass:=2"])
    assert custom.sensors == (AccelerometerConfig("ax", "right", "z", mass=2.0),)
    assert config_from_yaml(to_yaml(custom)) == custom
    assert Simulator(custom).accelerometer_names == ("ax",)
    assert Simulator(custom, accelerometers=()).accelerometer_names == ()
