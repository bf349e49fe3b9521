"""Soak of the condition monitor on the simulated twin, offline (no DDS): ``--minutes`` of the
healthy default spindle (1 % cage slip; ``--no-slip`` without) fed to the live monitor's
library (:mod:`rotor_bearing_sim.reproduction.monitor_runs`) at its defaults (2-s window,
1-s updates); prints the count of each status per bearing, the highest fault level seen, and
the false warnings the theory of the thresholds expects (:mod:`monitoring.false_alarms`).
Target: no WARN in 10 minutes.

    .venv/bin/python benchmarks/monitor_soak.py --minutes 10
"""
from __future__ import annotations

import argparse
import time
from collections import Counter

from rotor_bearing_sim.config import load_config
from rotor_bearing_sim.model.rotor import Rotor
from rotor_bearing_sim.monitoring.false_alarms import false_alarms_per_window
from rotor_bearing_sim.monitoring.monitor_config import MonitorConfig
from rotor_bearing_sim.reproduction.fault_runs import cage_slip
from rotor_bearing_sim.reproduction.monitor_runs import monitored


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--minutes", type=float, default=10.0, help="simulated minutes")
    p.add_argument("--no-slip", action="store_true", help="cage slip off")
    p.add_argument("--seed", type=int, default=0, help="faults.seed (slip and sensor noise)")
    args = p.parse_args(argv)
    cfg = load_config(None, [f"faults.seed:={args.seed}"]
                      + (cage_slip(0.0) if args.no_slip else []))
    monitor = MonitorConfig()
    counts: dict[str, Counter] = {}
    highest: dict[str, tuple[float, str]] = {}
    begin = time.monotonic()
    for t, statuses in monitored(cfg, 60.0 * args.minutes, monitor):
        for name, st in statuses.items():
            counts.setdefault(name, Counter())[st.level] += 1
            level = max((float(v) for k, v in st.values.items()
                         if k in ("bpfo_db", "bpfi_db", "bsf_db", "ftf_db")), default=0.0)
            if level > highest.get(name, (-1e9, ""))[0]:
                highest[name] = (level, f"{t:.0f} s: {st.message}")
            if st.level in ("WARN", "ERROR"):
                print(f"{t:8.1f} s {st.level} {st.message}", flush=True)
    wall = time.monotonic() - begin
    updates = sum(counts[next(iter(counts))].values())
    print(f"{args.minutes:g} min simulated ({'no slip' if args.no_slip else '1 % slip'}, seed "
          f"{args.seed}) in {wall:.0f} s: {updates} updates")
    for name, c in counts.items():
        print(f"{name}: " + ", ".join(f"{k} {c[k]}" for k in ("OK", "WARN", "ERROR", "STALE"))
              + f"; highest fault level {highest[name][0]:+.1f} dB ({highest[name][1]})")
    fs, freqs = cfg.simulation.sample_rate, Rotor(cfg).operating_frequencies(cfg.speed_rpm)
    thresholds = monitor.settings.thresholds
    for label, level in (("WARN", thresholds.warn_db), ("ERROR", thresholds.error_db)):
        expected = 0.0
        for b in cfg.bearings:
            f = freqs[b.name]
            sensors = sum(1 for s in cfg.sensors if s.bearing == b.name)
            expected += sensors * updates * false_alarms_per_window(
                level, f, fs, monitor.window_s, monitor.settings)
        print(f"theory (Gaussian noise, an upper bound): {expected:.3g} windows at {label} "
              f"(≥ {level:g} dB) expected")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
