"""Test-session set-up shared by every test module.

DDS isolation (before anything imports rclpy): ROS 2 traffic stays on this machine and each test
run picks its own domain, derived from the PID (100-199, below the 232 limit), unless the caller
exported one. The compiled kernels' cache is the package's own rule (``rotor_bearing_sim.
numba_cache``), exported here as NUMBA_CACHE_DIR so that every CLI subprocess shares it.
"""
import os

import pytest

from rotor_bearing_sim import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR)

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))


@pytest.fixture
def probe():
    """Publishers and an independent subscriber in this process (:class:`ros_harness.Probe`)."""
    from ros_harness import Probe

    p = Probe()
    yield p
    p.close()


@pytest.fixture
def nodes():
    """Console scripts in subprocesses, killed at the end of the test if still running."""
    from ros_harness import Nodes

    n = Nodes()
    yield n
    n.kill_all()
