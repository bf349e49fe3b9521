"""The shipped Foxglove layout (config/foxglove_layout.json) names only topics and fields that
exist: the twin's topics and column labels (rotor_bearing_sim.interface), the condition
monitor's topics, its indicator columns and its /diagnostics status names, the fields of the
ROS message types, and the outputs of the layout's own user scripts (which split the
row-major sample arrays into one array per column, as Foxglove's message paths cannot)."""
import json
import re
from pathlib import Path

import pytest

from rotor_bearing_sim.config import load_config
from rotor_bearing_sim.interface import (
    ACCELEROMETERS,
    DIAGNOSTICS,
    ENVELOPE_SPECTRUM,
    MONITOR_INDICATORS,
    POSE_STAMPED,
    TWIN_TOPICS,
    accelerometer_columns,
    envelope_spectrum_columns,
)
from rotor_bearing_sim.monitoring.monitor import INDICATOR_COLUMNS

LAYOUT = Path(__file__).resolve().parent.parent / "config" / "foxglove_layout.json"
#: the monitor's /diagnostics status names: this and the bearing's name
STATUS_PREFIX = "spindle_monitor: "
PANELS = {"Plot", "StateTransitions", "DiagnosticSummary", "DiagnosticStatusPanel"}
SCRIPT_PREFIX = "/studio_script/"
#: a message path: topic, then the field path
PATH = re.compile(r"^(/[A-Za-z0-9_/]+?)\.(.+)$")


@pytest.fixture(scope="module")
def layout():
    return json.loads(LAYOUT.read_text(encoding="utf-8"))


def panel_ids(node):
    """The panel ids of a mosaic layout tree."""
    if isinstance(node, str):
        return [node]
    return panel_ids(node["first"]) + panel_ids(node["second"])


def message_paths(config):
    """(path, series label) of every message path of a panel configuration."""
    out = [(p["value"], p.get("label")) for p in config.get("paths", [])]
    if "xAxisPath" in config:
        out.append((config["xAxisPath"]["value"], None))
    return out


def scripts(layout):
    """{output topic: (input topics, output fields)} of the layout's user scripts."""
    out = {}
    for node in layout["userNodes"].values():
        code = node["sourceCode"]
        inputs = json.loads(re.search(r"export const inputs = (\[.*?\]);", code).group(1))
        output = re.search(r'export const output = "([^"]+)";', code).group(1)
        body = re.search(r"type Output = \{(.*?)\};", code, re.S).group(1)
        fields = re.findall(r"(\w+): number\[\];", body)
        out[output] = (inputs, fields)
    return out


def message_fields(type_name: str, path: str) -> bool:
    """Whether ``path`` (dotted fields) exists in the ROS message type ``type_name``."""
    import importlib

    package, _, name = type_name.split("/")
    cls = getattr(importlib.import_module(f"{package}.msg"), name)
    for part in path.split("."):
        fields = cls.get_fields_and_field_types()
        if part not in fields:
            return False
        kind = fields[part]
        if "/" in kind:
            package, name = kind.split("/")
            cls = getattr(importlib.import_module(f"{package}.msg"), name)
    return True


def test_panels_are_foxglove_s_and_all_placed(layout):
    placed = panel_ids(layout["layout"])
    assert sorted(placed) == sorted(layout["configById"])
    assert {p.split("!")[0] for p in placed} <= PANELS
    assert {"Plot", "DiagnosticSummary"} <= {p.split("!")[0] for p in placed}


def test_topics_exist(layout):
    """Every topic is the twin's, the monitor's, /diagnostics or a user script's output; the
    scripts read the twin's and the monitor's topics and write under /studio_script/."""
    known = {"/" + t.lstrip("/") for t in TWIN_TOPICS} | {
        "/" + MONITOR_INDICATORS, "/" + ENVELOPE_SPECTRUM, DIAGNOSTICS}
    outputs = scripts(layout)
    assert outputs and all(o.startswith(SCRIPT_PREFIX) for o in outputs)
    assert {i for inputs, _ in outputs.values() for i in inputs} <= known
    for pid, config in layout["configById"].items():
        if "topicToRender" in config:
            assert config["topicToRender"] == DIAGNOSTICS, pid
        for path, _ in message_paths(config):
            topic = PATH.match(path).group(1)
            assert topic in known | set(outputs), (pid, path)


def test_script_fields_are_columns(layout):
    """The user scripts' fields are the columns of their input topic (the default sensors),
    and the plots use only those fields, as whole arrays ([:]) labelled by the column."""
    sensors = [s.name for s in load_config().sensors]
    columns = {"/" + ACCELEROMETERS: accelerometer_columns(sensors).split(","),
               "/" + ENVELOPE_SPECTRUM: envelope_spectrum_columns(sensors).split(",")}
    outputs = scripts(layout)
    for inputs, fields in outputs.values():
        (source,) = inputs
        assert set(fields) == set(columns[source]), (source, fields)
    used = 0
    for pid, config in layout["configById"].items():
        for path, label in message_paths(config):
            topic, field = PATH.match(path).groups()
            if topic in outputs:
                name = field.removesuffix("[:]")
                assert name in outputs[topic][1] and field.endswith("[:]"), (pid, path)
                assert label in (None, name), (pid, path, label)
                used += 1
    assert used >= 2 * len(sensors)


def test_indicator_indices_are_the_monitor_s_columns(layout):
    """monitor/indicators is a table (a row per sensor, INDICATOR_COLUMNS): a path data[i]
    plots row i // columns, column i % columns, which the series label names."""
    columns = INDICATOR_COLUMNS
    sensors = [s.name for s in load_config().sensors]
    indexed = 0
    for pid, config in layout["configById"].items():
        for path, label in message_paths(config):
            topic, field = PATH.match(path).groups()
            if topic == "/" + MONITOR_INDICATORS:
                index = re.fullmatch(r"data\[(\d+)\]", field)
                assert index, (pid, path)
                row, col = divmod(int(index.group(1)), len(columns))
                assert row < len(sensors) and label == f"{sensors[row]} {columns[col]}", path
                indexed += 1
    assert indexed >= len(sensors)


def test_message_fields_exist(layout):
    """Fields of typed messages: pose_stamped's geometry_msgs/PoseStamped, the
    DiagnosticStatus fields and the monitor's status names of the default bearings."""
    bearings = [b.name for b in load_config().bearings]
    filtered = []
    for pid, config in layout["configById"].items():
        for path, label in message_paths(config):
            topic, field = PATH.match(path).groups()
            if topic == "/" + POSE_STAMPED:
                assert message_fields("geometry_msgs/msg/PoseStamped", field), path
            elif topic == DIAGNOSTICS:
                m = re.fullmatch(r'status\[:\]\{name=="([^"]+)"\}\.(\w+)', field)
                assert m, path
                name, leaf = m.groups()
                assert message_fields("diagnostic_msgs/msg/DiagnosticStatus", leaf), path
                assert name.startswith(STATUS_PREFIX) and name[len(STATUS_PREFIX):] in bearings
                filtered.append(name[len(STATUS_PREFIX):])
    assert sorted(filtered) == sorted(bearings)
