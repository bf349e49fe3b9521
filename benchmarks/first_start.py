"""First start of the ``spindle_sim`` twin and the first fault set while it runs; prints figures.

The console script in a subprocess at real time, with an empty numba cache (cold: a first run
after installing or changing the kernels) and with the package's cache (warm, as after
``make setup``). An independent probe in this process measures, from the start of the process:
the first log line, the first sample (``mass_center/pose``; with the twin's CPU time then);
then, after ``--healthy`` s of samples, sets an outer-race spall through the parameter service
(as ``ros2 param set``), waits until /diagnostics names it and ``--after`` s more, and measures
the longest wall-time gap between two messages of the pose topic from the fault set on, the
simulated time lost (the twin's lag behind real time at the end less at the fault; 0 if no tick
stalled) and when /diagnostics first names the fault (cold: once its loop is compiled).

    .venv/bin/python benchmarks/first_start.py [--healthy 3] [--after 15] [--warm-only]
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rcl_interfaces.srv import SetParametersAtomically  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from std_msgs.msg import Float64MultiArray  # noqa: E402

from rotor_bearing_sim import interface, numba_cache  # noqa: E402

FAULT = {"bearings.left.faults.outer_race.depth": 2.0e-5,
         "bearings.left.faults.outer_race.width": 1.0e-3,
         "bearings.left.faults.outer_race.position_deg": 270.0}
START_TIMEOUT_S = 900.0  # a cold compile on a loaded machine


class Run:
    """The twin in a subprocess (its log read on a thread) and the probe node."""

    def __init__(self, cache_dir: str):
        self.start = time.monotonic()
        env = {**os.environ, numba_cache.ENV: cache_dir}
        self.proc = subprocess.Popen(
            [str(Path(sys.executable).parent / "spindle_sim")], env=env, text=True,
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        self.log: list[tuple[float, str]] = []
        threading.Thread(target=self._read_log, daemon=True).start()
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node("first_start_probe", context=self.context)
        self.poses: list[tuple[float, float]] = []  # (monotonic s, last sample's t)
        self.faulted_at: float | None = None  # monotonic s of the first status naming it
        self.node.create_subscription(Float64MultiArray, interface.POSE, self._on_pose,
                                      QoSProfile(depth=100))
        self.node.create_subscription(DiagnosticArray, interface.DIAGNOSTICS, self._on_diag, 10)
        self.client = self.node.create_client(SetParametersAtomically,
                                              "/spindle_sim/set_parameters_atomically")
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _read_log(self) -> None:
        for line in self.proc.stdout:
            self.log.append((time.monotonic() - self.start, line.rstrip()))

    def _on_pose(self, msg) -> None:
        self.poses.append((time.monotonic(), float(interface.unpack(msg)[2][-1, 0])))

    def _on_diag(self, msg) -> None:
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if "spall" in values.get("faults.left", "") and self.faulted_at is None:
                self.faulted_at = time.monotonic()

    def spin_until(self, predicate, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline or self.proc.poll() is not None:
                raise SystemExit("the twin stopped or did not answer in time; its log:\n"
                                 + "\n".join(line for _, line in self.log[-20:]))
            self.executor.spin_once(timeout_sec=0.05)

    def set_fault(self) -> float:
        """Set the spall; the monotonic time it was accepted."""
        future = self.client.call_async(SetParametersAtomically.Request(parameters=[
            Parameter(k, value=v).to_parameter_msg() for k, v in FAULT.items()]))
        self.spin_until(future.done, 60.0)
        if not future.result().result.successful:
            raise SystemExit(f"fault refused: {future.result().result.reason}")
        return time.monotonic()

    def close(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process, s (/proc/<pid>/stat fields 14, 15)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def measure(cache_dir: str, healthy: float, after: float) -> dict:
    run = Run(cache_dir)
    try:
        run.spin_until(lambda: run.poses, START_TIMEOUT_S)
        first_sample, first_cpu = run.poses[0][0] - run.start, cpu_seconds(run.proc.pid)
        run.spin_until(lambda: run.poses[-1][1] >= healthy, 60.0)
        run.spin_until(run.client.service_is_ready, 60.0)
        lag0 = run.poses[-1][0] - run.poses[-1][1]  # wall − sim at the fault
        set_at = run.set_fault()
        run.spin_until(lambda: run.faulted_at is not None, START_TIMEOUT_S)
        end = time.monotonic() + after
        run.spin_until(lambda: time.monotonic() >= end, after + 60.0)
        after_set = [w for w, _ in run.poses if w >= set_at]
        gap = max(b - a for a, b in zip([set_at, *after_set], after_set))
        lost = (run.poses[-1][0] - run.poses[-1][1]) - lag0
        ready = next((t for t, line in run.log if "stepping loops for every fault ready" in line),
                     None)
        return {"first_log": run.log[0][0] if run.log else float("nan"),
                "first_sample": first_sample, "first_cpu": first_cpu, "loops_ready": ready,
                "gap": gap, "lost": lost,
                "fault_seen": (run.faulted_at - set_at) if run.faulted_at else None,
                "log": [line for _, line in run.log]}
    finally:
        run.close()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--healthy", type=float, default=3.0, help="simulated s before the fault")
    p.add_argument("--after", type=float, default=10.0, help="wall s observed after the fault "
                   "is simulated")
    p.add_argument("--warm-only", action="store_true", help="skip the cold start")
    p.add_argument("--log", action="store_true", help="print the twin's log of each run")
    args = p.parse_args(argv)
    print(f"spindle_sim first start and first fault set ({args.healthy:g} s healthy, "
          f"{args.after:g} s observed after the fault is simulated); load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    runs = [("warm cache", numba_cache.CACHE_DIR or "")]
    cold = None if args.warm_only else tempfile.mkdtemp(prefix="numba_cold_")
    if cold:
        runs.insert(0, ("cold cache", cold))
    try:
        for label, cache in runs:
            r = measure(cache, args.healthy, args.after)
            ready = (f"{r['loops_ready']:.1f} s" if r["loops_ready"] is not None
                     else "not in the log")
            seen = f"{r['fault_seen']:.1f} s" if r["fault_seen"] is not None else "never"
            print(f"  {label}: first log line {r['first_log']:.1f} s, first sample "
                  f"{r['first_sample']:.1f} s ({r['first_cpu']:.1f} CPU s), every fault's loop "
                  f"ready {ready} after start; "
                  f"fault set: longest gap between pose messages {1e3 * r['gap']:.0f} ms, "
                  f"simulated time lost {r['lost']:.2f} s, fault in /diagnostics after {seen}")
            if args.log:
                print("\n".join("    | " + line for line in r["log"]))
    finally:
        if cold:
            shutil.rmtree(cold, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
