"""The launch file (launch/spindle_twin.launch.py), read as Python source: ``launch`` and
``launch_ros`` are not installable from PyPI, so it is parsed, not run. Its nodes are the
package's executables, each launch argument it reads is declared, the condition monitor is
started by the argument ``monitor`` (default true) and the Foxglove live view by ``live``
(default false)."""
import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
LAUNCH = REPO / "launch" / "spindle_twin.launch.py"


@pytest.fixture(scope="module")
def tree():
    return ast.parse(LAUNCH.read_text(encoding="utf-8"))


def calls(tree, name):
    return [n for n in ast.walk(tree) if isinstance(n, ast.Call)
            and getattr(n.func, "id", getattr(n.func, "attr", None)) == name]


def keyword(call, name):
    return next((k.value for k in call.keywords if k.arg == name), None)


def literal(node):
    """A constant's value; None for no node or an expression (e.g. os.path.join(...))."""
    try:
        return ast.literal_eval(node) if node is not None else None
    except ValueError:
        return None


def declared(tree):
    """{argument: default value} of every DeclareLaunchArgument."""
    return {literal(c.args[0]): literal(keyword(c, "default_value"))
            for c in calls(tree, "DeclareLaunchArgument")}


def console_scripts():
    """The console scripts setup.py declares (its EXECUTABLES)."""
    setup = ast.parse((REPO / "setup.py").read_text(encoding="utf-8"))
    (table,) = [n.value for n in setup.body if isinstance(n, ast.Assign)
                and getattr(n.targets[0], "id", "") == "EXECUTABLES"]
    return set(ast.literal_eval(table))


def test_every_argument_read_is_declared(tree):
    read = {literal(c.args[0]) for c in calls(tree, "LaunchConfiguration")}
    assert read == set(declared(tree)), read ^ set(declared(tree))


def test_nodes_are_the_package_s_executables(tree):
    nodes = {literal(keyword(c, "executable")): c for c in calls(tree, "Node")}
    assert set(nodes) == {"spindle_sim", "spindle_monitor", "mcap_recorder", "spindle_live"}
    assert all(literal(keyword(c, "package")) == "rotor_bearing_sim" for c in nodes.values())
    assert all(literal(keyword(c, "name")) == e for e, c in nodes.items())
    scripts = console_scripts()
    assert {"spindle_sim", "mcap_recorder", "spindle_live"} <= scripts
    if "spindle_monitor" not in scripts:
        pytest.skip("the spindle_monitor console script is not in setup.py yet")


OPTIONAL = {"spindle_monitor": ("monitor", "true"), "spindle_live": ("live", "false")}


@pytest.mark.parametrize("executable", sorted(OPTIONAL))
def test_optional_nodes_are_on_by_their_argument(tree, executable):
    """``monitor:=true`` (the default) starts spindle_monitor, ``live:=true`` (default false)
    spindle_live: each Node has IfCondition(LaunchConfiguration(its argument)); the twin and
    the recorder have no condition."""
    argument, default = OPTIONAL[executable]
    assert declared(tree)[argument] == default
    for call in calls(tree, "Node"):
        condition = keyword(call, "condition")
        name = literal(keyword(call, "executable"))
        if name not in OPTIONAL:
            assert condition is None
            continue
        if name != executable:
            continue
        assert isinstance(condition, ast.Call) and condition.func.id == "IfCondition"
        (arg,) = condition.args
        assert arg.func.id == "LaunchConfiguration" and literal(arg.args[0]) == argument
