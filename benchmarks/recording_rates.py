"""Recording size: MB per simulated second of the twin's topics, per recorder preset and chunk
compression, and what a 10 min run takes on disk.

Simulates the default twin (the embedded grinding spindle, its accelerometers) for a few seconds
and writes its messages as the node publishes them (sample arrays every 1/publish_rate s,
``stiffness/samples`` at every stiffness_decimation-th sample, the latest K^cg and D^cg per
message) into a Recording, through the same writer as ``mcap_recorder``. No ROS needed.

    .venv/bin/python benchmarks/recording_rates.py [--seconds 3]
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from rotor_bearing_sim import interface
from rotor_bearing_sim.config import load_config
from rotor_bearing_sim.dataset.mcap_case import ARRAY_QOS, sample_array_cdr
from rotor_bearing_sim.model.dynamics import Simulator
from rotor_bearing_sim.nodes.mcap_recorder import PRESETS
from rotor_bearing_sim.recording.writer import COMPRESSIONS, Recording


def twin_messages(seconds: float) -> list[tuple[int, str, bytes]]:
    """(publish time ns, topic, CDR) of ``seconds`` of the default twin's array topics."""
    cfg = load_config()
    sim = Simulator(cfg)
    per_message = round(cfg.simulation.sample_rate / cfg.twin.publish_rate)
    every = cfg.twin.stiffness_decimation
    loads = interface.bearing_load_columns(sim.rotor.bearing_names)
    sensors = interface.accelerometer_columns(sim.accelerometer_names)
    out = []
    for _ in range(round(seconds * cfg.twin.publish_rate)):
        s = sim.run(per_message, every)
        ns = round(s.t[-1] * 1e9)
        k_rows = s.stiffness.reshape(len(s.matrix_rows), 25)
        blocks = {
            interface.POSE: (interface.POSE_COLUMNS, np.column_stack([s.t, s.q])),
            interface.ACCELERATION: (interface.ACCELERATION_COLUMNS,
                                     np.column_stack([s.t, s.qdd])),
            interface.BEARING_LOADS: (loads, np.column_stack(
                [s.t, s.bearing_loads.reshape(len(s.t), -1)])),
            interface.STIFFNESS_SAMPLES: (interface.STIFFNESS_COLUMNS,
                                          np.column_stack([s.t[s.matrix_rows], k_rows])),
            interface.ACCELEROMETERS: (sensors, np.column_stack([s.t, s.accelerometers])),
            interface.STIFFNESS: (interface.MATRIX_LABELS, s.stiffness[-1]),
            interface.DAMPING: (interface.MATRIX_LABELS, s.damping[-1]),
        }
        out += [(ns, topic, sample_array_cdr(columns, rows))
                for topic, (columns, rows) in blocks.items()]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="simulated seconds (s)")
    args = ap.parse_args()
    messages = twin_messages(args.seconds)
    print(f"{len(messages)} messages, {args.seconds:g} s of the default twin\n")
    print(f"{'preset':8} {'compression':12} {'MB/s':>7} {'10 min, GB':>11} {'write, s':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for preset, topics in PRESETS.items():
            kept = [m for m in messages if m[1] in topics]
            for compression in COMPRESSIONS:
                path = Path(tmp) / f"{preset}_{compression}.mcap"
                start = time.perf_counter()
                rec = Recording(path, compression=compression)
                for name in dict.fromkeys(m[1] for m in kept):
                    rec.add_topic("/" + name, interface.ARRAY_TYPE, (ARRAY_QOS,), "")
                for ns, name, data in kept:
                    rec.write("/" + name, ns, ns, data)
                rec.close()
                wall = time.perf_counter() - start
                rate = path.stat().st_size / args.seconds / 1e6
                print(f"{preset:8} {compression:12} {rate:7.2f} {rate * 0.6:11.2f} {wall:9.2f}")


if __name__ == "__main__":
    main()
