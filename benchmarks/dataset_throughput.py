"""Throughput of ``spindle_dataset``: the same study on 1 and on 2 local workers, side by side
in one run (cases per minute and their ratio; target ≥ 1.7× on a 2-core machine for 8 cases
of 1 s), simulated seconds per wall second of the study beside the integrator's own, the
per-case shares of a 5 s case (integration, analysis, set-up with the warm compiled-kernel
cache, writing the file and record; target: the integration ≥ 60 % of the case's wall time
with the default analysis) and the stored size against the raw array bytes (≤ 1.2×).

    python benchmarks/dataset_throughput.py [--cases 8] [--duration 1] [--long 5]
                                            [--analysis indicators|envelope]

Prints the figures, with the CPU time the workers got (on a shared machine, fewer CPUs than
workers bound the speed-up); runs in temporary directories it removes.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import tempfile
import time

from rotor_bearing_sim.dataset import store
from rotor_bearing_sim.dataset.build import build
from rotor_bearing_sim.dataset.cases import expand
from rotor_bearing_sim.dataset.study import ANALYSES, parse_study

SIGNALS = ["accelerometers"]  # the default


def study(cases: int, duration: float, analysis: str):
    doc = {"duration": duration, "signals": SIGNALS, "analysis": analysis,
           "fixed": {"bearings.left.faults.outer_race.width": 1.0e-3,
                     "bearings.left.faults.cage_slip": 0.01},
           "vary": {"bearings.left.faults.outer_race.depth": [0.0, 2.0e-5]},
           "random": {"count": max(1, cases // 2), "seed": 1,
                      "ranges": {"speed_rpm": [1000.0, 6000.0]}}}
    s = parse_study(doc, "benchmark study")
    return s, expand(s)


def _children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(s, cases, workers: int) -> tuple[float, float, list[float], list[dict]]:
    """Wall time (s) of the whole run, the CPU time its workers got (s), the times (s from
    its start) at which the cases finished, and their records."""
    with tempfile.TemporaryDirectory(prefix="dataset_bench_") as out:
        cpu = _children_cpu_s()
        clock = _Clock()
        build(s, cases, os.path.join(out, "d"), workers=workers,
              progress=lambda total, before: clock)
        wall = time.perf_counter() - clock.start
        cpu = _children_cpu_s() - cpu  # the workers have ended: their time is counted
        records = list(store.read_records(os.path.join(out, "d")).values())
    return wall, cpu, clock.times, records


class _Clock:
    """Stands in for the progress bar: notes when each case finished."""

    def __init__(self):
        self.start = time.perf_counter()
        self.times: list[float] = []

    def update(self, done: int) -> None:
        self.times.append(time.perf_counter() - self.start)

    def close(self) -> None:
        pass


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=8)
    p.add_argument("--duration", type=float, default=1.0, help="s per case")
    p.add_argument("--long", type=float, default=5.0, help="s of the shares' case")
    p.add_argument("--analysis", choices=ANALYSES, default=ANALYSES[0])
    args = p.parse_args()
    s, cases = study(args.cases, args.duration, args.analysis)
    print(f"{len(cases)} cases of {args.duration:g} s ({', '.join(SIGNALS)}; analysis "
          f"{args.analysis}), {os.cpu_count()} CPUs; wall time includes starting the workers "
          "and loading their kernels")
    rates, steady = {}, {}
    for workers in (1, 2):
        wall, cpu, times, records = run(s, cases, workers)
        rates[workers] = 60.0 * len(records) / wall
        # once every worker has finished its first case
        steady[workers] = 60.0 * (len(times) - workers) / (times[-1] - times[workers - 1])
        raw = sum(r["raw_bytes"] for r in records)
        stored = sum(r["bytes"] for r in records)
        simulated = args.duration * len(records)
        integrating = sum(r["simulate_s"] for r in records)
        print(f"  {workers} worker{'s' if workers > 1 else ' '}: {wall:6.1f} s, "
              f"{rates[workers]:6.1f} cases/min ({steady[workers]:6.1f} after each worker's "
              f"first case), {simulated / wall:.2f} simulated s per wall s (one integrator "
              f"alone: {simulated / integrating:.2f}); the workers got {cpu / wall:.2f} CPUs "
              f"on average; stored {stored / 1e6:.1f} MB = {stored / raw:.3f} × the raw "
              f"{raw / 1e6:.1f} MB")
    print(f"  speed-up 2 vs 1 worker: {rates[2] / rates[1]:.2f}× overall, "
          f"{steady[2] / steady[1]:.2f}× after the first cases (target ≥ 1.7×)")

    long_study, long_cases = study(4, args.long, args.analysis)
    _, _, _, records = run(long_study, long_cases, 1)
    records.sort(key=lambda r: r["index"])
    print(f"shares of a {args.long:g} s case's wall time on one worker (analysis "
          f"{args.analysis}):")
    shares = []
    for r in records:
        wall = r["wall_time_s"]
        shares.append(100.0 * r["simulate_s"] / wall)
        rest = wall - r["simulate_s"] - r["analyse_s"] - r["setup_s"] - r["write_s"]
        print(f"  {r['id']}: wall {wall:.2f} s = integration {r['simulate_s']:.2f} "
              f"({shares[-1]:.0f} %) + analysis {r['analyse_s']:.2f} + set-up "
              f"{r['setup_s']:.2f} + writing {r['write_s']:.2f} + rest {rest:.2f}")
    print(f"  integration's share, median: {statistics.median(shares):.0f} % (target ≥ 60 %)")


if __name__ == "__main__":
    main()
