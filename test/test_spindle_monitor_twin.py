"""spindle_monitor on the running twin, each in its own process: the twin healthy → OK for
every bearing; an outer-race, a ball and an inner-race spall set through the twin's parameter
service → the monitor names that fault of that bearing within window + 2 update periods, and
OK again as long after the spall is removed. The bands follow a speed change.

The twin runs on its defaults (1 % cage slip on every bearing, as real bearings). A race
spall must be an ERROR naming it; the ball spall, whose impacts are modulated by the load
zone at f_c and spread over sidebands, a WARN or ERROR naming the ball (its 2×BSF line
stands some 15-25 dB above the floor in a 2-s window). The levels reached are printed with
-s. Its own module, so that its twin and monitor are gone before the other monitor tests
start."""
from __future__ import annotations

import time

import pytest
from geometry_msgs.msg import Wrench
from ros_harness import Nodes, Probe, wait_until
from test_spindle_monitor import (
    LATENCY_S,
    SLACK_S,
    STARTUP_S,
    UPDATE_S,
    Session,
    is_ok,
    monitor_args,
    naming,
)

pytestmark = [pytest.mark.ros, pytest.mark.slow]


@pytest.fixture(scope="module")
def twin(tmp_path_factory):
    """The twin at 1000 rpm and the monitor, running through the module's tests in order."""
    logs = tmp_path_factory.mktemp("monitor")
    probe, nodes = Probe(), Nodes()
    session = Session(probe)
    try:
        nodes.start("spindle_sim", log=logs / "twin.log")
        nodes.start("spindle_monitor", *monitor_args(),
                    log=logs / "monitor.log")
        yield session
    finally:
        nodes.kill_all()
        probe.close()
        print((logs / "monitor.log").read_text()[-3000:])


def test_healthy_twin_is_ok_for_every_bearing(twin):
    start = time.monotonic()
    for bearing in ("left", "right"):
        twin.wait_for(bearing, is_ok, "OK", start, timeout=STARTUP_S)
    later = time.monotonic()
    wait_until(lambda: len({s[1] for s in twin.since(later) if s[2] != "STALE"}) == 2
               and len(twin.since(later)) >= 6, "three more updates")
    assert not [s for s in twin.since(start) if s[2] == "ERROR"]


def inject(twin, bearing: str, part: str, name: str, levels=("ERROR",), **fault) -> None:
    """Set a spall on the running twin: the monitor names it at one of ``levels`` within the
    latency; removed, OK again within the same."""
    params = {f"bearings.{bearing}.faults.{part}.{k}": v for k, v in fault.items()}
    start = time.monotonic()
    twin.set_parameters("spindle_sim", **params)
    found = twin.wait_for(bearing, lambda s: s[2] in levels and naming(name)(s), name, start,
                          timeout=30.0)
    latency = found[0] - start
    wait_until(lambda: time.monotonic() > found[0] + 3 * UPDATE_S, "three more updates")
    faulty = [f"{s[2]} {s[3]}" for s in twin.since(start, bearing)]
    print(f"{bearing} {part}: reported after {latency:.1f} s: {faulty}")
    assert latency <= LATENCY_S + SLACK_S, faulty
    start = time.monotonic()
    twin.set_parameters("spindle_sim", **{f"bearings.{bearing}.faults.{part}.depth": 0.0})
    cleared = twin.wait_for(bearing, is_ok, "OK after the spall is removed", start)
    print(f"{bearing} {part} removed: OK after {cleared[0] - start:.1f} s")
    assert cleared[0] - start <= LATENCY_S + SLACK_S


def test_outer_race_spall_in_the_load_zone(twin):
    inject(twin, "left", "outer_race", "outer race", depth=2e-5, width=1e-3,
           position_deg=270.0)


def test_ball_spall(twin):
    inject(twin, "left", "ball", "ball", ("WARN", "ERROR"), depth=2e-5, width=1e-3)


def test_inner_race_spall_under_a_radial_cutting_force(twin):
    """At 3000 rpm (the bands follow the speed: the monitor's speed_rpm value) with 200 N
    radial cutting force."""
    start = time.monotonic()
    twin.set_parameters("spindle_sim", speed_rpm=3000.0)
    wait_until(lambda: twin.wrench.get_subscription_count() > 0, "the twin's cutting_force")
    msg = Wrench()
    msg.force.x = 200.0
    twin.wrench.publish(msg)
    for bearing in ("left", "right"):
        twin.wait_for(bearing, lambda s: is_ok(s) and s[4].get("speed_rpm") == "3000",
                      "OK at 3000 rpm", start)
    inject(twin, "left", "inner_race", "inner race", depth=2e-5, width=1e-3)
