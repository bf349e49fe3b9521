"""Cost of the ``spindle_monitor`` node watching the twin's four default accelerometers at real
time; prints figures.

1. The library: one :func:`rotor_bearing_sim.monitoring.analyse` of a 2 s window at 25.6 kHz,
   with the Fast Kurtogram and with the band of an earlier kurtogram (what the monitor does
   between its sensors' turns), ms per sensor.
2. The node: CPU % of one core over ``--seconds`` (its user + system time from
   /proc/<pid>/stat), the twin at real-time factor 1 in another process, the default window
   (2 s), update period (1 s) and ``band_updates`` (16). Target: at most 10 % of a core.

The machine's load average is printed with the figures: on a shared machine every figure is
higher than on an idle one. This process relays the twin's ``spindle_config`` (adding the
characteristic frequencies if the twin does not publish them) and counts the statuses.

    .venv/bin/python benchmarks/monitor_cost.py [--seconds 20] [-p NAME:=VALUE ...]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))

import numpy as np  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from node_cost import Twin, cpu_seconds  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile  # noqa: E402

from rotor_bearing_sim import interface  # noqa: E402
from rotor_bearing_sim.config import config_from_yaml, frequencies_from_yaml, to_yaml  # noqa
from rotor_bearing_sim.frequencies import CharacteristicFrequencies  # noqa: E402
from rotor_bearing_sim.monitoring import analyse  # noqa: E402

TARGET_CPU = 10.0  # % of a core
LATCHED = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
BIN = Path(sys.executable).parent


def library(repeats: int = 5) -> None:
    fs, x = 25600.0, np.random.default_rng(0).normal(size=51200)
    freqs = CharacteristicFrequencies(16.67, 7.15, 114.4, 152.3, 55.5)
    first = analyse(x, fs, freqs)
    for label, kurtogram in (("with the kurtogram", None), ("with an earlier band", first
                                                            .kurtogram)):
        begin = time.perf_counter()
        for _ in range(repeats):
            analyse(x, fs, freqs, kurtogram=kurtogram)
        print(f"analyse, 2 s at 25.6 kHz, {label}: "
              f"{1e3 * (time.perf_counter() - begin) / repeats:.1f} ms per sensor")


def statuses(twin: Twin) -> list[tuple[float, int]]:
    """On the twin's probe node: the monitor's statuses as they come (monotonic time,
    level)."""
    levels: list[tuple[float, int]] = []

    def on_diagnostics(msg: DiagnosticArray) -> None:
        levels.extend((time.monotonic(), s.level if isinstance(s.level, int) else s.level[0])
                      for s in msg.status if s.name.startswith("spindle_monitor: "))
    twin.node.create_subscription(DiagnosticArray, interface.DIAGNOSTICS, on_diagnostics, 50)
    return levels


def node(seconds: float, params: list[str]) -> None:
    twin = Twin("real_time_factor:=1.0")
    levels = statuses(twin)
    monitor = subprocess.Popen(
        [str(BIN / "spindle_monitor"), "--ros-args",
         *(a for p in params for a in ("-p", p))],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 90.0
        while sum(1 for _, level in levels if level != 3) < 4:  # 3: STALE
            if time.monotonic() > deadline or monitor.poll() is not None:
                raise SystemExit("the monitor did not start assessing")
            time.sleep(0.1)
        time.sleep(2.0)  # past the first turn of every sensor's kurtogram
        load = os.getloadavg()[0]
        begin = time.monotonic()
        cpu0, twin0 = cpu_seconds(monitor.pid), cpu_seconds(twin.proc.pid)
        time.sleep(seconds)
        wall = time.monotonic() - begin
        cpu = 100.0 * (cpu_seconds(monitor.pid) - cpu0) / wall
        twin_cpu = 100.0 * (cpu_seconds(twin.proc.pid) - twin0) / wall
        updates = sum(1 for t, _ in levels if t >= begin) / 2  # two bearings
        print(f"spindle_monitor, 4 sensors at 25.6 kHz, twin at factor 1: {cpu:.1f} % of a "
              f"core over {wall:.0f} s ({updates:.0f} updates; target <= {TARGET_CPU:g} %; "
              f"the twin {twin_cpu:.1f} %; load average {load:.2f} on {os.cpu_count()} "
              "cores)")
    finally:
        monitor.terminate()
        try:
            monitor.wait(timeout=30)
        except subprocess.TimeoutExpired:
            monitor.kill()
        twin.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("-p", dest="params", action="append", default=[],
                        metavar="NAME:=VALUE", help="a parameter of spindle_monitor")
    a = parser.parse_args()
    library()
    node(a.seconds, a.params)


if __name__ == "__main__":
    main()
