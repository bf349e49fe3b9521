"""The exceptions rcl raises for bad ``--ros-args`` (and for a failed ``rclpy.init``), which
rclpy names only in its private C module (``rclpy.impl.implementation_singleton``; rclpy 7.x of
Jazzy exports no public alias). This module is the one place that reaches them: should a later
rclpy move them, both fall back to their base :class:`RuntimeError`, so that rcl's errors still
exit 2 with one line instead of a traceback; ``test/test_node_parameters.py`` checks that the
installed rclpy still provides them."""
from __future__ import annotations

try:
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

    RCLError: type[Exception] = _rclpy.RCLError
    UnknownROSArgsError: type[Exception] = _rclpy.UnknownROSArgsError
except (ImportError, AttributeError):  # pragma: no cover - an rclpy that moved them
    RCLError = UnknownROSArgsError = RuntimeError

#: whether the installed rclpy provides rcl's own exception classes
NAMED = RCLError is not RuntimeError
