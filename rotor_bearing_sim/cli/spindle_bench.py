"""``spindle_bench``: speed of the compiled integrator (:mod:`rotor_bearing_sim.model.dynamics`)
on one core: µs per RK4 step, steps per second and the real-time factor (simulated s per wall s),
best of N runs, plus the JIT warm-up time.

    spindle_bench [--config FILE] [-p NAME:=VALUE ...] [--duration S] [--repeat N]
                  [--no-cold-start] [--json]

The benchmarked configuration is the given one (default: the embedded grinding spindle, 2 × 16
balls, nonlinear contact, cage rotation, RK4 at 51.2 kHz) with C_v = 40 N·s/m on every bearing
and μa = μb = 18 µm (Section 3.4), then the ``-p`` overrides; it is timed healthy and without
housing accelerometers (the rotor's integrator alone). Also timed, with the runs of all models
interleaved so that a load on the machine falls on each alike: the quasi-linear model (Eq 67),
the frozen cage (K_std), the configured accelerometers (``sensors``), and a faulted bearing: an
outer-race spall (1 mm × 20 µm, in the load zone at 270°) on the first bearing, 1 % cage slip on
every bearing and the accelerometers, with its speed relative to the healthy one (target
≥ 0.8×). Warm-up: the first call in this process, and the import and first call of a fresh
process with the numba cache as configured (warm) and with an empty temporary cache (cold).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Sequence

from ..config import SpindleConfig, load_config, to_yaml
from ..errors import ProbeError
from ..model.dynamics import Simulator
from .common import UsageError, config_file, parser, positive_float, print_json, run, sample_count

PROG = "spindle_bench"
BENCH_DAMPING = 40.0  # N·s/m per ball contact (Section 3.4)
BENCH_ECCENTRICITY = 18e-6  # m, μa = μb (Section 3.4)
VARIANTS = (("quasi_linear", "quasi-linear K^cg q + D^cg q̇ (Eq 67)",
             {"model.contact_model": "quasi_linear"}),
            ("cage_rotation_false", "cage frozen (K_std)", {"model.cage_rotation": False}))
FAULT_SPALL = {"depth": 2.0e-5, "width": 1.0e-3, "position_deg": 270.0}  # m, m, deg
FAULT_SLIP = 0.01  # cage-speed fraction (std)
#: the faulted model's speed relative to the healthy default that the twin must keep
FAULTED_TARGET = 0.8
PROBE_TIMEOUT_S = 900.0

# run in a fresh interpreter: import time, then set-up + first call (JIT compile or cache load)
PROBE = """
import json, sys, time
t0 = time.perf_counter()
from rotor_bearing_sim.config import config_from_yaml
from rotor_bearing_sim.model.dynamics import Simulator
t1 = time.perf_counter()
Simulator(config_from_yaml(sys.stdin.read())).run(1)
json.dump({"import_s": t1 - t0, "first_call_s": time.perf_counter() - t1}, sys.stdout)
"""


def build_parser() -> argparse.ArgumentParser:
    p = parser(PROG, "Speed of the compiled integrator on one core (µs per RK4 step, real-time "
                     "factor, JIT warm-up) for the default spindle with C_v = 40 N·s/m and "
                     "18 µm unbalance, and for the quasi-linear and frozen-cage models.")
    p.add_argument("--duration", type=positive_float, default=1.0, metavar="S",
                   help="simulated seconds per timed run (default 1)")
    p.add_argument("--repeat", type=int, default=5, metavar="N",
                   help="timed runs per model; the best counts (default 5)")
    p.add_argument("--no-cold-start", action="store_true",
                   help="skip the cold-cache warm-up probe (it recompiles everything, "
                        "tens of seconds)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    return p


def bench_config(args) -> SpindleConfig:
    """The configuration with the bench's damping and unbalance, then the -p overrides."""
    path = None if args.config is None else config_file(args.config)
    names = load_config(path, args.params).bearings
    settings = [f"bearings.{b.name}.damping:={BENCH_DAMPING!r}" for b in names]
    settings += [f"rotor.eccentricity_a:={BENCH_ECCENTRICITY!r}",
                 f"rotor.eccentricity_b:={BENCH_ECCENTRICITY!r}"]
    return load_config(path, settings + list(args.params))


def faulted_config(cfg: SpindleConfig) -> SpindleConfig:
    """``cfg`` with the bench's faults: the outer-race spall :data:`FAULT_SPALL` on the first
    bearing and the cage slip :data:`FAULT_SLIP` on every bearing."""
    first = cfg.bearings[0].name
    faults = {f"bearings.{first}.faults.outer_race.{k}": v for k, v in FAULT_SPALL.items()}
    faults.update({f"bearings.{b.name}.faults.cage_slip": FAULT_SLIP for b in cfg.bearings})
    return cfg.with_parameters(**faults)


def time_models(models: dict[str, Simulator], duration: float, repeat: int) -> dict:
    """Per model: best-of-``repeat`` wall time of ``duration`` simulated seconds (one
    Simulator.run call each, continuing from the previous state; the models' runs taken in
    turn), and this process's first call."""
    first = {}
    for name, sim in models.items():
        start = time.perf_counter()
        sim.run(1)
        first[name] = time.perf_counter() - start
    walls: dict[str, list[float]] = {name: [] for name in models}
    for _ in range(repeat):
        for name, sim in models.items():
            n = max(1, int(round(duration * sim.sample_rate)))
            t0 = time.perf_counter()
            sim.run(n)
            walls[name].append(time.perf_counter() - t0)
    out = {}
    for name, sim in models.items():
        n = max(1, int(round(duration * sim.sample_rate)))
        best = min(walls[name])
        steps = n * sim.steps_per_sample
        simulated = n / sim.sample_rate
        out[name] = {"us_per_step": 1e6 * best / steps, "steps_per_s": steps / best,
                     "real_time_factor": simulated / best, "best_wall_s": best,
                     "median_wall_s": statistics.median(walls[name]), "steps": steps,
                     "simulated_s": simulated,
                     "first_call_s": first[name]}
    return out


def probe(cfg: SpindleConfig, cache_dir: str | None) -> dict:
    """Import and first-call times of a fresh interpreter; ``cache_dir`` replaces
    NUMBA_CACHE_DIR (None: inherited)."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    try:
        res = subprocess.run([sys.executable, "-c", PROBE], input=to_yaml(cfg), env=env,
                             capture_output=True, text=True, timeout=PROBE_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        raise ProbeError(f"warm-up probe: no answer in {PROBE_TIMEOUT_S} s") from None
    if res.returncode != 0:
        tail = res.stderr.strip().splitlines()[-1:] or ["no output"]
        raise ProbeError(f"warm-up probe failed: {tail[0]}")
    return json.loads(res.stdout)


def bench(cfg: SpindleConfig, duration: float, repeat: int, cold: bool) -> dict:
    build = time.perf_counter()
    models = {"default": Simulator(cfg, accelerometers=())}
    first_build = time.perf_counter() - build
    for name, _, overrides in VARIANTS:
        models[name] = Simulator(cfg.with_parameters(**overrides), accelerometers=())
    models["accelerometers"] = Simulator(cfg)
    models["faulted"] = Simulator(faulted_config(cfg))
    timed = time_models(models, duration, repeat)
    result = timed.pop("default")
    result["first_call_s"] += first_build
    what = dict((name, text) for name, text, _ in VARIANTS)
    sensors = ", ".join(a.name for a in cfg.sensors) or "none"
    what["accelerometers"] = f"healthy, housing accelerometers ({sensors})"
    spall = FAULT_SPALL
    what["faulted"] = (f"outer-race spall {1e3 * spall['width']:g} mm × "
                       f"{1e6 * spall['depth']:g} µm on {cfg.bearings[0].name}, "
                       f"{100 * FAULT_SLIP:g} % cage slip, accelerometers")
    result["variants"] = {name: {"description": what[name], **r,
                                 "vs_default": r["steps_per_s"] / result["steps_per_s"]}
                          for name, r in timed.items()}
    result["faulted_target"] = FAULTED_TARGET
    warmup = {"this_process_first_call_s": result["first_call_s"],
              "warm_cache": probe(cfg, None), "cold_cache": None}
    if cold:
        tmp = tempfile.mkdtemp(prefix="numba_cold_")
        try:
            warmup["cold_cache"] = probe(cfg, tmp)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    sim = cfg.simulation
    result.update({
        "warmup": warmup,
        "configuration": {
            "bearings": {b.name: b.ball_count for b in cfg.bearings},
            "contact_model": cfg.model.contact_model, "cage_rotation": cfg.model.cage_rotation,
            "coupling": cfg.model.coupling, "damping": {b.name: b.damping for b in cfg.bearings},
            "eccentricity": [cfg.rotor.eccentricity_a, cfg.rotor.eccentricity_b],
            "speed_rpm": cfg.speed_rpm, "step_s": sim.step,
            "step_rate_hz": sim.sample_rate * sim.steps_per_sample,
            "sample_rate_hz": sim.sample_rate,
        },
        "repeat": repeat,
        "machine": {"cpu_count": os.cpu_count(), "load_average_1min": os.getloadavg()[0],
                    "processor": platform.processor() or platform.machine(),
                    "python": platform.python_version()},
    })
    return result


def _row(name: str, r: dict) -> str:
    return (f"  {name:<22}{r['us_per_step']:10.3f}{r['steps_per_s']:14.4g}"
            f"{r['real_time_factor']:12.1f}{r.get('vs_default', 1.0):11.2f}×")


def render(r: dict) -> str:
    c = r["configuration"]
    balls = " + ".join(str(n) for n in c["bearings"].values())
    damping = ", ".join(f"{v:g}" for v in sorted(set(c["damping"].values())))
    w = r["warmup"]

    def fresh(p):
        return f"{p['first_call_s']:.2f} s (+ {p['import_s']:.2f} s import)"

    lines = [
        f"{PROG}: {balls} balls, {c['speed_rpm']:g} rpm, C_v {damping} N·s/m, unbalance "
        f"{1e6 * c['eccentricity'][0]:g}/{1e6 * c['eccentricity'][1]:g} µm, RK4 step "
        f"{1e6 * c['step_s']:.4g} µs ({c['step_rate_hz'] / 1e3:g} kHz); "
        f"{r['simulated_s']:g} s simulated per run, best of {r['repeat']}, one core",
        f"  {'model':<22}{'µs/step':>10}{'steps/s':>14}{'real time ×':>12}{'vs healthy':>12}",
        _row(f"{c['contact_model']}" + (", cage" if c["cage_rotation"] else ""), r),
    ]
    lines += [_row(name, v) for name, v in r["variants"].items()]
    f = r["variants"]["faulted"]
    lines.append(f"faulted: {f['description']}: {f['vs_default']:.2f}× the healthy speed "
                 f"(target ≥ {r['faulted_target']:g}×)")
    lines.append(f"JIT warm-up (set-up + first call): this process "
                 f"{w['this_process_first_call_s']:.2f} s; new process, warm cache "
                 f"{fresh(w['warm_cache'])}"
                 + (f"; cold cache {fresh(w['cold_cache'])}" if w["cold_cache"] else ""))
    m = r["machine"]
    lines.append(f"machine: {m['cpu_count']} cores, load average {m['load_average_1min']:.2f} "
                 "(other processes share the cores: figures vary)")
    return "\n".join(lines)


#: most samples the timed runs of one model may simulate together (about half an hour)
MAX_TIMED_SAMPLES = 50_000_000


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    if args.repeat < 1:
        raise UsageError(f"--repeat {args.repeat}: must be at least 1")
    cfg = bench_config(args)
    # one Simulator.run call per timed run: its arrays t, q, qd, qdd, loads (float64)
    n = sample_count("--duration", args.duration, cfg.simulation.sample_rate,
                     8 * (16 + 5 * len(cfg.bearings)))
    if n * args.repeat > MAX_TIMED_SAMPLES:
        raise UsageError(f"--repeat {args.repeat} × --duration {args.duration:g}: "
                         f"{n * args.repeat} samples per model, more than {MAX_TIMED_SAMPLES} "
                         "(hours of timing); fewer repeats or a shorter duration")
    result = bench(cfg, args.duration, args.repeat, not args.no_cold_start)
    if args.json:
        print_json(result)
    else:
        print(render(result))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    return run(PROG, lambda: _main(argv))


if __name__ == "__main__":
    raise SystemExit(main())
