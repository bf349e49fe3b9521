"""Console-script entry points of the nodes (``spindle_sim``, ``mcap_recorder``,
``mcap_player``).

SIGINT and SIGTERM end the process quietly with status 0 from its first instant, while the node
module (numpy, rclpy, the compiled kernels) is still importing: nothing is open yet, so the
handler leaves at once with ``os._exit`` (an exception raised there would surface inside whatever
C extension is importing, as its ImportError, or be swallowed). From ``rclpy.init`` on,
:func:`rotor_bearing_sim.recording.ros_interop.run` takes them over (a signal while the node is
being built ends it, status 0, once it is).
"""
from __future__ import annotations

import importlib
import os
import signal


def _leave(_signum, _frame):
    os._exit(0)


def _main(module: str) -> int:
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, _leave)
    return importlib.import_module(f"rotor_bearing_sim.nodes.{module}").main()


def spindle_sim() -> int:
    return _main("spindle_sim")


def mcap_recorder() -> int:
    return _main("mcap_recorder")


def mcap_player() -> int:
    return _main("mcap_player")
