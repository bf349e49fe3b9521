"""Speed of the compiled integrator with faults and housing accelerometers against the
healthy default (one core): µs per RK4 step and the real-time factor, best of N runs, for

- ``healthy``: the default spindle (2 × 16 balls, nonlinear contact, cage rotation, RK4 at
  51.2 kHz, C_v = 40 N·s/m, μa = μb = 18 µm), what ``spindle_bench`` times;
- ``healthy+sensors``: the same with the four default accelerometers;
- ``faulty``: an outer-race spall (1 mm × 20 µm, left bearing), 1 % cage slip on both
  bearings and the four accelerometers.

    python benchmarks/fault_speed.py [--duration S] [--repeat N]
"""
from __future__ import annotations

import argparse
import time

from rotor_bearing_sim.config import default_accelerometers, load_config
from rotor_bearing_sim.model.dynamics import Simulator

CASES = {
    "healthy": ([], False),
    "healthy+sensors": ([], True),
    "faulty": (["bearings.left.faults.outer_race.depth:=2.0e-5",
                "bearings.left.faults.cage_slip:=0.01",
                "bearings.right.faults.cage_slip:=0.01"], True),
}


def time_case(overrides: list[str], sensors: bool, duration: float, repeat: int) -> float:
    """Best wall time (s) of ``duration`` simulated seconds."""
    cfg = load_config(None, overrides)
    sim = Simulator(cfg, accelerometers=default_accelerometers([b.name for b in cfg.bearings])
                    if sensors else ())
    sim.run(1)
    n = int(round(duration * sim.sample_rate))
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        sim.run(n)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=1.0, help="simulated s per run")
    p.add_argument("--repeat", type=int, default=5, help="runs per case; the best counts")
    args = p.parse_args()
    cfg = load_config()
    steps = round(args.duration * cfg.simulation.sample_rate) * cfg.simulation.steps_per_sample
    healthy = None
    print(f"{'case':18s} {'µs/step':>8s} {'× real time':>12s} {'vs healthy':>11s}")
    for name, (overrides, sensors) in CASES.items():
        wall = time_case(overrides, sensors, args.duration, args.repeat)
        healthy = healthy or wall
        print(f"{name:18s} {1e6 * wall / steps:8.3f} {args.duration / wall:12.1f} "
              f"{healthy / wall:10.2f}×")


if __name__ == "__main__":
    main()
