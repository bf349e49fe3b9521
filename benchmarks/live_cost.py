"""Cost of the Foxglove live view ``spindle_live`` beside the twin at real time; prints figures.

The twin (``spindle_sim``, default configuration, real-time factor 1) and ``spindle_live``
run as console scripts; this process is one Foxglove WebSocket client that subscribes to
every topic the bridge advertises and reads every message. Printed, over ``--seconds``
windows: the bridge's CPU (% of one core: its user + system time from /proc/<pid>/stat), the
bare integrator's CPU at real time (``Simulator.run`` in this process: CPU s per simulated s,
measured before and after the bridge's window), their ratio (target: at most 1), what the
client received, and the bridge's own count of messages forwarded and dropped (whole run).

    .venv/bin/python benchmarks/live_cost.py [--seconds 10] [--port 8765]
"""
from __future__ import annotations

import argparse
import asyncio
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))

import websockets  # noqa: E402

from rotor_bearing_sim.config import SpindleConfig  # noqa: E402
from rotor_bearing_sim.model.dynamics import Simulator  # noqa: E402

TARGET_RATIO = 1.0
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")
WARM_UP_S = 5.0  # the twin's start (compiled-kernel cache), discovery, subscriptions
SUBPROTOCOL = "foxglove.sdk.v1"


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process, s (/proc/<pid>/stat fields 14, 15)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def integrator_cpu(sim_seconds: float) -> float:
    """CPU s per simulated s of the bare integrator (default configuration)."""
    cfg = SpindleConfig()
    sim = Simulator(cfg)
    sim.run(256, cfg.twin.stiffness_decimation)  # compiled kernels loaded
    n = int(sim_seconds * sim.sample_rate)
    start = time.process_time()
    sim.run(n, cfg.twin.stiffness_decimation)
    return (time.process_time() - start) / sim_seconds


class Reader:
    """A Foxglove client on a thread: subscribes to every channel advertised, counts what
    arrives."""

    def __init__(self, url: str):
        self.url = url
        self.messages = 0
        self.bytes = 0
        self.topics: set[str] = set()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=lambda: asyncio.run(self._run()), daemon=True)
        self._thread.start()

    async def _run(self) -> None:
        async with websockets.connect(self.url, subprotocols=[SUBPROTOCOL], max_size=None,
                                      open_timeout=60) as ws:
            while not self._stop.is_set():
                try:
                    raw = await asyncio.wait_for(ws.recv(), 0.2)
                except asyncio.TimeoutError:
                    continue
                if isinstance(raw, str):
                    body = json.loads(raw)
                    if body["op"] == "advertise":
                        subs = [{"id": c["id"], "channelId": c["id"]} for c in body["channels"]]
                        self.topics |= {c["topic"] for c in body["channels"]}
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                else:
                    self.messages += 1
                    self.bytes += len(raw)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=10)


def start(executable: str, *params: str, log) -> subprocess.Popen:
    args = [str(Path(sys.executable).parent / executable), "--ros-args"]
    for p in params:
        args += ["-p", p]
    return subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=10.0, help="measurement window, s")
    p.add_argument("--port", type=int, default=0, help="the bridge's port (0: any free one)")
    args = p.parse_args(argv)
    before = integrator_cpu(args.seconds / 2)
    with tempfile.TemporaryFile("w+") as log:
        twin = start("spindle_sim", "real_time_factor:=1.0", log=log)
        live = start("spindle_live", f"port:={args.port}", log=log)
        reader = None
        try:
            deadline = time.monotonic() + 120.0
            url = None
            while url is None:
                if time.monotonic() > deadline or live.poll() is not None:
                    raise SystemExit("spindle_live did not start")
                time.sleep(0.2)
                log.seek(0)
                found = re.findall(r"live view on (ws://\S+)", log.read())
                url = found[0] if found else None
            reader = Reader(url)
            time.sleep(WARM_UP_S)
            cpu0, wall0, n0, b0 = (cpu_seconds(live.pid), time.monotonic(), reader.messages,
                                   reader.bytes)
            time.sleep(args.seconds)
            cpu1, wall1, n1, b1 = (cpu_seconds(live.pid), time.monotonic(), reader.messages,
                                   reader.bytes)
        finally:
            if reader is not None:
                reader.close()
            for proc in (live, twin):
                proc.terminate()
                proc.wait(timeout=30)
            log.seek(0)
            totals = re.findall(r"forwarded (\d+) messages; (\d+) dropped", log.read())
    after = integrator_cpu(args.seconds / 2)
    wall = wall1 - wall0
    bridge = (cpu1 - cpu0) / wall
    integrator = 0.5 * (before + after)
    ratio = bridge / integrator
    print(f"spindle_live beside spindle_sim at real time, one client taking every topic "
          f"({len(reader.topics)} topics), {args.seconds:g} s window:")
    print(f"  bridge CPU            {100 * bridge:6.1f} % of a core")
    print(f"  bare integrator CPU   {100 * integrator:6.1f} % of a core at real time "
          f"(before {100 * before:.1f} %, after {100 * after:.1f} %)")
    print(f"  ratio                 {ratio:6.2f} (target <= {TARGET_RATIO:g})"
          + ("  (target missed)" if ratio > TARGET_RATIO else ""))
    print(f"  client received       {(n1 - n0) / wall:6.0f} messages/s, "
          f"{(b1 - b0) / wall / 1e6:.1f} MB/s")
    if totals:
        print(f"  bridge, whole run     {totals[-1][0]} messages forwarded, {totals[-1][1]} "
              "dropped for a client not keeping up")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
