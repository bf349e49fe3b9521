"""``spindle_demo``: the main job of ``make demo``: the twin, its condition monitor and the
recorder on the embedded default (1000 rpm, or ``--speed-rpm``), a bearing fault injected
while they run.

Starts ``mcap_recorder``, ``spindle_monitor`` and ``spindle_sim`` (as ``ros2 run`` would, each
its own process) for a bounded simulated time. The twin runs healthy until ``--fault-at``
(simulated s), when the demo sets an outer-race spall on the left bearing in its load zone
through the twin's parameter service (``bearings.left.faults.outer_race.depth`` 20 µm,
``width`` 1 mm, ``position_deg`` 270, one atomic ``set_parameters_atomically`` call). The
monitor's /diagnostics statuses (``spindle_monitor: <bearing>``) are printed as they change,
e.g. ``t=6.0 s left: OK → ERROR outer race (BPFO 114.4 Hz) +17 dB``. Once the twin has
exited the recorder is stopped and the log analysed as ``spindle_fft`` does: the vertical
displacement y, the element K_35 of K^cg, and the housing accelerometers' squared envelope
spectra over the monitor's window (WINDOW_S) before the fault and at the end, side by side in
dB. Leaves in ``--out``: ``spindle.mcap``, ``spectrum_y.png``, ``spectrum_k35.png``,
``envelope_healthy_vs_faulty.png`` and ``summary.json``. The amplitude spectra leave out the
start-up transient (the first 0.5 s, or a tenth of a shorter run).

With ``--live-port`` the Foxglove live view ``spindle_live`` runs beside them on
ws://127.0.0.1:PORT and the demo prints the address to open in Foxglove.

SIGINT or SIGTERM while the nodes run stops them (SIGINT, then SIGTERM and SIGKILL after GRACE_S
each), keeps the log recorded so far, skips the analysis and exits 0.
"""
from __future__ import annotations

import ctypes
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from typing import Sequence

from .. import envelope_analysis, log_analysis, numba_cache, plots
from ..config import ConfigError, SpindleConfig, to_yaml
from ..errors import NodeFailure
from ..interface import (
    ACCELERATION_COLUMNS,
    ACCELEROMETERS,
    CLOCK,
    DIAGNOSTICS,
    POSE,
    POSE_COLUMNS,
    STIFFNESS_COLUMNS,
)
from . import common

PROG = "spindle_demo"
STARTUP_TIMEOUT_S = 60.0  # first start compiles the kernels (numba cache)
GRACE_S = 5.0  # s a node has to stop before the next, stronger signal (as ros2 launch waits)
POLL_S = 0.1  # s between checks of the children and of a stop request
PR_SET_PDEATHSIG = 1  # prctl option (linux/prctl.h)
#: set by SIGINT / SIGTERM while the nodes run
STOP = threading.Event()
#: the monitor's node name (its topics are recorded with the twin's) and its statuses' prefix
MONITOR = "spindle_monitor"
STATUS_PREFIX = MONITOR + ": "
#: s analysed by the monitor (its window_s) and between its updates (update_period)
WINDOW_S = 2.0
UPDATE_S = 1.0
#: the injected fault: an outer-race spall in the left bearing's load zone
FAULT_BEARING = "left"
FAULT = {"depth": 2.0e-5, "width": 1.0e-3, "position_deg": 270.0}
LEVELS = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
#: cage slip of every bearing (fraction): real bearings slip 1-2 %, so that their impacts are
#: not strictly periodic; the monitor's cepstral pre-whitening removes strictly periodic
#: components (the healthy bearing's varying-compliance comb at BPFO among them)
CAGE_SLIP = 0.01


def build_parser() -> common.Parser:
    p = common.parser(PROG, "Run the spindle twin with its condition monitor and the MCAP "
                            "recorder for a bounded time, inject an outer-race spall on the "
                            "left bearing, print the monitor's status changes, then the "
                            "spectra of y and K_35 and the healthy and faulty envelope spectra "
                            "from the log.")
    p.add_argument("--duration", type=common.positive_float, default=10.0, metavar="S",
                   help="simulated seconds (default 10)")
    p.add_argument("--speed-rpm", type=common.finite_float, metavar="RPM",
                   help="spindle speed (default: the configuration's; replaces -p speed_rpm)")
    p.add_argument("--cage-slip", type=common.finite_float, default=CAGE_SLIP, metavar="F",
                   help=f"cage slip of every bearing, the standard deviation of its cage speed "
                   f"as a fraction (default {CAGE_SLIP:g}, as in real bearings: the impacts are "
                   "not strictly periodic; replaces -p bearings.<name>.faults.cage_slip)")
    p.add_argument("--fault-at", type=common.finite_float, metavar="S",
                   help=f"simulated s at which the spall is set (default 40 %% of the "
                   f"duration; at least {WINDOW_S + 0.5:g} s of healthy run and "
                   f"{WINDOW_S + 2 * UPDATE_S:g} s of faulty run)")
    p.add_argument("--out", default="demo_output", metavar="DIR",
                   help="output directory (default demo_output); its spindle.mcap is replaced")
    p.add_argument("--real-time-factor", type=common.finite_float, default=1.0, metavar="F",
                   help="simulated s per wall s (default 1; 0 = as fast as possible, which "
                   "the monitor may not keep up with)")
    p.add_argument("--live-port", type=int, metavar="PORT",
                   help="also serve the run live to Foxglove on ws://127.0.0.1:PORT "
                   "(spindle_live; default: no live view)")
    return p


def _live_url(args) -> str | None:
    """The live view's address (None without --live-port)."""
    if args.live_port is None:
        return None
    if not 1 <= args.live_port <= 65535:
        raise common.UsageError(f"--live-port {args.live_port}: must be a TCP port in "
                                "[1, 65535]")
    return f"ws://127.0.0.1:{args.live_port}"


def _fault_at(args) -> float:
    """The simulated time of the fault: a healthy window before it (after 0.5 s of start-up),
    the monitor's latency (window and two updates) after it."""
    at = 0.4 * args.duration if args.fault_at is None else args.fault_at
    low, high = WINDOW_S + 0.5, args.duration - WINDOW_S - 2 * UPDATE_S
    if not low <= at <= high:
        raise common.UsageError(
            f"--fault-at {at:g}: must lie in [{low:g}, duration - {WINDOW_S + 2 * UPDATE_S:g}]"
            f" s" + (f" (--duration {args.duration:g} is too short: at least "
                     f"{low + WINDOW_S + 2 * UPDATE_S:g} s)" if low > high else ""))
    return at


def _node(entry: str, params_file: str, *params: str) -> list[str]:
    """The command line of a node started through its console-script entry point (signals
    request a stop from the start)."""
    argv = [sys.executable, "-c", "from rotor_bearing_sim.nodes.entry import " + entry
            + f"; raise SystemExit({entry}())", "--ros-args"]
    if params_file:
        argv += ["--params-file", params_file]
    for p in params:
        argv += ["-p", p]
    return argv


def _start(argv: list[str]) -> subprocess.Popen:
    """Start a node that gets SIGTERM if the demo dies, even by SIGKILL (Linux: the parent
    death signal; elsewhere only the demo's own stop applies)."""
    def die_with_parent() -> None:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)

    return subprocess.Popen(argv, preexec_fn=die_with_parent if sys.platform == "linux" else None)


def _stop(proc: subprocess.Popen) -> int:
    """Stop a node: SIGINT, then SIGTERM and SIGKILL after GRACE_S each; its exit status."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            break
        proc.send_signal(sig)
        try:
            proc.wait(GRACE_S)
        except subprocess.TimeoutExpired:
            pass
    return proc.wait()


def _request_stop(_signum, _frame) -> None:
    STOP.set()


def _configure(args) -> SpindleConfig:
    cfg = common.config_from_args(args)
    settings = [("--real-time-factor", {"real_time_factor": args.real_time_factor}),
                ("--cage-slip", {f"bearings.{b.name}.faults.cage_slip": args.cage_slip
                                 for b in cfg.bearings})]
    if args.speed_rpm is not None:
        settings.append(("--speed-rpm", {"speed_rpm": args.speed_rpm}))
    for option, values in settings:
        try:
            cfg = cfg.with_parameters(**values)
        except ConfigError as e:
            raise common.UsageError(f"{option} {next(iter(values.values())):g}: {e}") from None
    # the log's arrays (float64): pose, acceleration, bearing loads, every n-th K^cg
    columns = (len(POSE_COLUMNS.split(",")) + len(ACCELERATION_COLUMNS.split(","))
               + 1 + 5 * len(cfg.bearings) + 1 + len(cfg.sensors)
               + len(STIFFNESS_COLUMNS.split(",")) / max(1, cfg.twin.stiffness_decimation))
    disk = os.path.abspath(args.out)
    while not os.path.isdir(disk):  # --out or the directory it will be created in
        disk = os.path.dirname(disk)
    common.writable_dir("--out", disk)
    common.sample_count("--duration", args.duration, cfg.simulation.sample_rate, 8 * columns,
                        disk=disk)
    try:
        return cfg.with_parameters(max_duration=args.duration, wait_for_subscribers=1)
    except ConfigError as e:  # the recorder sees every sample
        raise common.UsageError(f"--duration {args.duration:g}: {e}") from None


def _output_dir(out: str) -> str:
    """Create ``--out`` and return the log's path in it."""
    if not out:
        raise common.UsageError("--out '': an empty directory name")
    if os.path.exists(out) and not os.path.isdir(out):
        raise common.UsageError(f"--out {out}: not a directory")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise common.UsageError(f"--out {out}: {e.strerror}") from None
    common.writable_dir("--out", out)
    log = os.path.join(out, "spindle.mcap")
    if os.path.isdir(log):
        raise common.UsageError(f"--out {out}: {log} is a directory")
    return log


class Watcher:
    """The demo's own ROS node: simulation time from /clock, the monitor's statuses from
    /diagnostics (printed as they change), and the fault set through the twin's parameter
    service once simulation time reaches ``fault_at``. rclpy is imported here only: the demo's
    signal handling stays its own."""

    def __init__(self, fault_at: float):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from rcl_interfaces.srv import SetParametersAtomically
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter
        from rclpy.signals import SignalHandlerOptions
        from rosgraph_msgs.msg import Clock

        self._rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(PROG, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.fault_at = fault_at
        self.sim_time = 0.0
        self.statuses: dict[str, str] = {}
        self.transitions: list[dict] = []
        self.fault_set_s: float | None = None
        self._request = SetParametersAtomically.Request(parameters=[
            Parameter(f"bearings.{FAULT_BEARING}.faults.outer_race.{k}", value=v)
            .to_parameter_msg() for k, v in FAULT.items()])
        self._client = self.node.create_client(SetParametersAtomically,
                                               "/spindle_sim/set_parameters_atomically")
        self._future = None
        self.node.create_subscription(Clock, CLOCK, self._on_clock, 10)
        self.node.create_subscription(DiagnosticArray, DIAGNOSTICS, self._on_diagnostics, 50)

    def spin(self, timeout_s: float) -> None:
        """Take what arrived within ``timeout_s``; NodeFailure if the twin refused the fault."""
        self.executor.spin_once(timeout_sec=timeout_s)
        if self._future is not None and self._future.done():
            result = self._future.result().result
            self._future = None
            if not result.successful:
                raise NodeFailure(f"spindle_sim refused the fault: {result.reason}")
            self.fault_set_s = self.sim_time
            print(f"t={self.sim_time:.1f} s {FAULT_BEARING}: outer-race spall set "
                  f"(depth {FAULT['depth'] * 1e6:g} µm, width {FAULT['width'] * 1e3:g} mm, at "
                  f"{FAULT['position_deg']:g}°)", flush=True)

    def monitor_listening(self) -> bool:
        """Whether the monitor's subscription to the accelerometers is in the graph (the twin
        started after it, the monitor's window fills from the first sample)."""
        return any(info.node_name == MONITOR
                   for info in self.node.get_subscriptions_info_by_topic("/" + ACCELEROMETERS))

    def _on_clock(self, msg) -> None:
        self.sim_time = msg.clock.sec + 1e-9 * msg.clock.nanosec
        if (self.sim_time >= self.fault_at and self.fault_set_s is None
                and self._future is None and self._client.service_is_ready()):
            self._future = self._client.call_async(self._request)

    def _on_diagnostics(self, msg) -> None:
        for status in msg.status:
            if not status.name.startswith(STATUS_PREFIX):
                continue
            bearing = status.name[len(STATUS_PREFIX):]
            level = status.level if isinstance(status.level, int) else ord(status.level)
            new = LEVELS.get(level, str(level))
            old = self.statuses.get(bearing)
            if new == old:
                continue
            self.statuses[bearing] = new
            message = status.message.removeprefix(f"{bearing}: ")
            self.transitions.append({"t": self.sim_time, "bearing": bearing, "from": old,
                                     "to": new, "message": message})
            change = new if old is None else f"{old} → {new}"
            print(f"t={self.sim_time:.1f} s {bearing}: {change} {message}", flush=True)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self._rclpy.shutdown(context=self.context)


def _watch_until(watcher: Watcher, watched: list, done, limit_s: float, event: str,
                 late: str) -> None:
    """Spin ``watcher`` until ``done()`` or a stop request; NodeFailure if a ``watched``
    (name, process) exits first (before ``event``) or after ``limit_s`` s (``late``)."""
    end = time.monotonic() + limit_s
    while not done() and not STOP.is_set():
        for name, proc in watched:
            if proc.poll() is not None:
                raise NodeFailure(f"{name} exited with status {proc.returncode} before {event}")
        if time.monotonic() > end:
            raise NodeFailure(late)
        watcher.spin(POLL_S)


def _record(args, cfg: SpindleConfig, log: str, watcher: Watcher) -> float | None:
    """Run the recorder, the monitor and the twin to the end of the run, the fault set on
    time; the wall time, or None if a signal stopped them. NodeFailure if a node fails."""
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", prefix=f"{PROG}_",
                                     delete=False) as f:
        f.write(to_yaml(cfg))  # the effective configuration, overrides included
        params_file = f.name
    nodes: list[subprocess.Popen] = []
    print(f"{PROG}: starting mcap_recorder, {MONITOR} and spindle_sim; the twin loads its "
          f"compiled kernels from {numba_cache.CACHE_DIR} (a first run compiles them, a "
          "minute or more: `make setup` does it ahead)", flush=True)
    try:
        recorder = _start(_node("mcap_recorder", "", f"output:={log}"))  # its default topics
        nodes.append(recorder)
        monitor = _start(_node(MONITOR, "", f"update_period:={UPDATE_S}",
                               f"window_s:={WINDOW_S}"))
        nodes.append(monitor)
        watched = [("mcap_recorder", recorder), (MONITOR, monitor)]
        url = _live_url(args)
        if url is not None:
            watched.append(("spindle_live", _start(_node("spindle_live", "",
                                                         f"port:={args.live_port}"))))
            nodes.append(watched[-1][1])
            print(f"live view: open {url} in Foxglove (Open connection → Foxglove WebSocket; "
                  "layout config/foxglove_layout.json)", flush=True)
        _watch_until(watcher, watched, watcher.monitor_listening, STARTUP_TIMEOUT_S,
                     "the twin started", f"{MONITOR} did not subscribe to /{ACCELEROMETERS} "
                     f"within {STARTUP_TIMEOUT_S:g} s")
        twin = _start(_node("spindle_sim", params_file))
        nodes.append(twin)
        start = time.monotonic()
        limit = STARTUP_TIMEOUT_S + 10.0 * args.duration + 60.0
        _watch_until(watcher, watched, lambda: twin.poll() is not None, limit,
                     "the twin finished", f"spindle_sim did not finish within {limit:g} s (the "
                     "twin waits for the recorder's subscriptions: did mcap_recorder start?)")
        wall = time.monotonic() - start
        if STOP.is_set():
            return None
        if twin.returncode != 0:
            raise NodeFailure(f"spindle_sim exited with status {twin.returncode}")
        # the monitor first, while the recorder still acknowledges its last messages (the
        # twin, gone, waited for its own acknowledgements)
        for proc, name in ((monitor, MONITOR), (recorder, "mcap_recorder")):
            end = time.monotonic() + 0.5  # the last messages in flight
            while time.monotonic() < end and not STOP.is_set():
                watcher.spin(POLL_S)
            status = _stop(proc)
            if status != 0 and not STOP.is_set():
                raise NodeFailure(f"{name} exited with status {status}")
        return None if STOP.is_set() else wall
    finally:
        for proc in reversed(nodes):  # the twin first: the recorder keeps what it sent
            _stop(proc)
        os.unlink(params_file)


def _envelopes(log: str, duration: float, fault_at: float, out: str) -> dict:
    """The accelerometers' envelope analysis over the monitor's window before the fault and
    at the end of the run, plotted side by side in dB; the bearings' statuses of each."""
    healthy = envelope_analysis.analyse(log, start_s=fault_at - WINDOW_S, duration_s=WINDOW_S)
    faulty = envelope_analysis.analyse(log, start_s=duration - WINDOW_S, duration_s=WINDOW_S)
    png = os.path.join(out, "envelope_healthy_vs_faulty.png")
    plots.envelope_comparison_png(healthy, faulty, png, titles=("healthy", "faulty"))
    return {"plot": png, **{name: {"start_s": r.start_s, "end_s": r.end_s,
                                   "bearings": r.as_dict()["bearings"]}
                            for name, r in (("healthy", healthy), ("faulty", faulty))}}


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    cfg = _configure(args)
    fault_at = _fault_at(args)
    _live_url(args)
    log = _output_dir(args.out)
    if os.path.exists(log):
        os.remove(log)
    previous = {s: signal.signal(s, _request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    watcher = Watcher(fault_at)
    try:
        wall = _record(args, cfg, log, watcher)
    finally:  # a signal during the analysis interrupts it as in any CLI
        watcher.close()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        STOP.clear()
    if wall is None:
        print(f"{PROG}: stopped by a signal; the log recorded so far is {log}", file=sys.stderr)
        return 0
    if watcher.fault_set_s is None:
        raise NodeFailure(f"the fault was not set: spindle_sim's parameter service did not "
                          f"answer before the end of the run at {args.duration:g} s")
    summary = {"log": log, "simulated_s": args.duration, "wall_s": wall,
               "fault": {"bearing": FAULT_BEARING, "part": "outer_race", **FAULT,
                         "set_at_s": watcher.fault_set_s},
               "monitor": watcher.transitions, "analyses": {}}
    settle = min(0.5, 0.1 * args.duration)  # s: the start-up transient is left out
    for name, which in (("y", {"topic": POSE, "column": "y"}), ("k35", {"element": "3,5"})):
        png = os.path.join(args.out, f"spectrum_{name}.png")
        result = log_analysis.analyse(log, start_s=settle, **which)
        plots.spectrum_png(result, png)
        summary["analyses"][name] = {"plot": png, **{k: result.as_dict()[k] for k in (
            "signal", "unit", "frequency_resolution_hz", "peaks",
            "characteristic_frequencies_hz")}}
    summary["envelope"] = _envelopes(log, args.duration, watcher.fault_set_s, args.out)
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(common.to_jsonable(summary), f, indent=2)
    print(f"\n{PROG}: {args.duration:g} s simulated in {wall:.1f} s wall; log {log}")
    for name, res in summary["analyses"].items():
        top = ", ".join(f"{p['frequency_hz']:.2f} Hz {p['label'] or '?'} "
                        f"({p['amplitude']:.3g} {res['unit']})" for p in res["peaks"][:4])
        print(f"  {res['signal']}: {top}  → {res['plot']}")
    env = summary["envelope"]
    for b, now in env["faulty"]["bearings"].items():
        before = env["healthy"]["bearings"][b]
        print(f"  envelope {b}: healthy {before['status']} ({before['reason']}), faulty "
              f"{now['status']} ({now['reason']})")
    print(f"  → {env['plot']}")
    if not any(t["bearing"] == FAULT_BEARING and t["to"] in ("WARN", "ERROR")
               for t in watcher.transitions):
        print(f"{PROG}: warning: the monitor reported no fault on the {FAULT_BEARING} bearing",
              file=sys.stderr)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    return common.run(PROG, lambda: _main(argv))


if __name__ == "__main__":
    raise SystemExit(main())
