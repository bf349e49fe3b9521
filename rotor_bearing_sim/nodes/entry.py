"""Console-script entry points of the nodes (``spindle_sim``, ``mcap_recorder``,
``mcap_player``, ``spindle_monitor``,
``spindle_live``).

SIGINT and SIGTERM request a stop (:mod:`.stop_request`) from the moment this module is imported,
some 25–50 ms after the interpreter starts, while the node module (numpy, rclpy, the compiled
kernels) is still importing. A request made then takes effect when the imports end (about 1 s):
:func:`rotor_bearing_sim.nodes.runtime.run` returns 0 without starting the node.
"""
from __future__ import annotations

import importlib

from .stop_request import handle_signals


def _main(module: str) -> int:
    handle_signals()
    return importlib.import_module(f"rotor_bearing_sim.nodes.{module}").main()


def spindle_sim() -> int:
    return _main("spindle_sim")


def mcap_recorder() -> int:
    return _main("mcap_recorder")


def mcap_player() -> int:
    return _main("mcap_player")


def spindle_monitor() -> int:
    return _main("spindle_monitor")


def spindle_live() -> int:
    return _main("spindle_live")
