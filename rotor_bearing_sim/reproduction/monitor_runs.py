"""The live condition monitor on the simulated twin, without ROS: the twin's housing
accelerometers in the blocks its node publishes (``publish_rate``), its ``spindle_config``
with the characteristic frequencies, and a :class:`~..monitoring.monitor.Monitor` update
every ``update_period`` of simulated time, as the ``spindle_monitor`` node does it live.
Shared by the monitor's tests and its soak benchmark."""
from __future__ import annotations

from typing import Iterator, Mapping

import numpy as np

from ..config import SpindleConfig, to_yaml
from ..model.dynamics import Simulator
from ..monitoring.monitor import BearingStatus, Monitor
from ..monitoring.monitor_config import MonitorConfig


def monitored(cfg: SpindleConfig, seconds: float, monitor: MonitorConfig = MonitorConfig(),
              faults: Mapping[float, SpindleConfig] | None = None
              ) -> Iterator[tuple[float, dict[str, BearingStatus]]]:
    """The statuses by bearing at each update over ``seconds`` s of the twin of ``cfg``
    (from t = 0, the monitor's time the simulated one), with the bearing ``faults`` of the
    configurations given by start time (s) set while running (:meth:`Simulator.set_faults`).
    Yields (t, statuses)."""
    sim = Simulator(cfg)
    fs = sim.sample_rate
    block = max(1, round(fs / cfg.twin.publish_rate))
    live = Monitor(monitor)
    live.set_spindle_config(to_yaml(cfg, frequencies=sim.rotor.operating_frequencies(
        cfg.speed_rpm)))
    columns = ("t", *sim.accelerometer_names)
    pending = sorted((faults or {}).items())
    next_update = monitor.update_period
    while sim.time < seconds:
        while pending and pending[0][0] <= sim.time:
            sim.set_faults(pending.pop(0)[1])
        s = sim.run(block)
        assert s.accelerometers is not None  # the configuration's sensors
        live.feed(columns, np.column_stack((s.t, s.accelerometers)), sim.time)
        if sim.time >= next_update - 0.5 / fs:
            update = live.update(sim.time)
            next_update += monitor.update_period
            yield sim.time, {st.name: st for st in update.statuses}
