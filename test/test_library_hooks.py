"""The two places that reach into another library's private names, because it has no public
one: argparse's pattern of a negative number (``cli.common.Parser``) and rcl's exception
classes (``nodes.rcl_errors``). Each is guarded; these tests fail when the installed version no
longer has what the guard expects, so that a Python or rclpy upgrade is noticed here."""
import argparse
import importlib.metadata
import re
import sys

import pytest
from rclpy.utilities import remove_ros_args

from rotor_bearing_sim.cli import common
from rotor_bearing_sim.errors import UsageError
from rotor_bearing_sim.nodes import rcl_errors, runtime


def test_python_is_in_the_range_whose_argparse_has_the_pattern():
    """setup.py's python_requires starts at 3.10; argparse has had the attribute, a compiled
    pattern, since Python 2.7, and 3.14 still has it."""
    assert (3, 10) <= sys.version_info[:2] <= (3, 14)
    assert isinstance(argparse.ArgumentParser()._negative_number_matcher, re.Pattern)


@pytest.mark.parametrize("text, value", [("-5e2", -500.0), ("-500", -500.0), ("-.5", -0.5),
                                         ("-1.5E-3", -1.5e-3), ("-inf", -float("inf"))])
def test_negative_numbers_in_any_notation_are_values(text, value):
    p = common.parser("prog", "", config=False)
    p.add_argument("--x", type=float)
    p.add_argument("--load", type=float, nargs=2)
    args = p.parse_args(["--x", text, "--load", text, "1"])
    assert args.x == value and args.load == [value, 1.0]


def test_options_still_are_options():
    p = common.parser("prog", "")
    p.add_argument("--x", type=float)
    assert p.parse_args(["-p", "speed_rpm:=1.0", "--x", "-2"]).params == ["speed_rpm:=1.0"]
    with pytest.raises(UsageError, match="--x: expected one argument"):
        p.parse_args(["--x", "-p"])
    with pytest.raises(UsageError, match="unrecognized arguments: -e5"):
        p.parse_args(["-e5"])


def test_rclpy_is_jazzy_and_names_rcl_errors():
    """Jazzy's rclpy 7.x keeps rcl's exceptions in its C module: the guard found them."""
    assert importlib.metadata.version("rclpy").split(".")[0] == "7"
    assert rcl_errors.NAMED
    assert issubclass(rcl_errors.UnknownROSArgsError, RuntimeError)
    with pytest.raises(rcl_errors.UnknownROSArgsError):
        remove_ros_args(["prog", "--ros-args", "--no-such-ros-option"])


def test_an_unknown_ros_argument_is_one_line_and_exit_2(capsys):
    def make_node(**_):
        raise AssertionError("the node must not be built")

    code = runtime.run("prog", make_node, args=["prog", "--ros-args", "--no-such-ros-option"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--no-such-ros-option" in err, err
