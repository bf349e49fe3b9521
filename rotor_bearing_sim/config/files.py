"""Parameters files and texts: reading a ROS 2 params file with ``NAME:=VALUE`` overrides into a
:class:`~.spindle.SpindleConfig`, and the YAML text the twin publishes on ``spindle_config``
(with the bearings' characteristic frequencies) and its inverse."""
from __future__ import annotations

import os
from typing import Any, Iterable, Mapping

import yaml

from .. import schema
from ..frequencies import FREQUENCY_KEYS, CharacteristicFrequencies
from ..schema import ConfigError, load_yaml, parse_override, unflatten
from .parameters import FREQUENCIES_PREFIX, parse_parameters, to_parameters
from .spindle import SpindleConfig

NODE_NAME = "spindle_sim"


def read_params_file(path: str | os.PathLike, node_name: str = NODE_NAME) -> dict[str, Any]:
    """The flat parameters of ``node_name`` (default the twin) in a ROS 2 params file."""
    return schema.read_params_file(path, node_name)


def params_from_document(doc: Any, where: str, node_name: str = NODE_NAME) -> dict[str, Any]:
    return schema.params_from_document(doc, where, node_name)


def load_config(path: str | os.PathLike | None = None,
                overrides: Iterable[str] = ()) -> SpindleConfig:
    """Read a params file (None: the embedded default) and apply ``NAME:=VALUE`` overrides."""
    flat = read_params_file(path) if path is not None else {}
    for text in overrides:
        name, value = parse_override(text)
        flat[name] = value
    return parse_parameters(flat)


def to_yaml(cfg: SpindleConfig, node_name: str = NODE_NAME,
            frequencies: Mapping[str, CharacteristicFrequencies] | None = None) -> str:
    """``cfg`` as a ROS 2 parameters file (what the node publishes on ``spindle_config``), with
    the bearings' characteristic ``frequencies`` ({bearing: frequencies}, computed at a
    contact angle) under ``characteristic_frequencies`` if given: derived values for
    subscribers, ignored when the file is read back."""
    flat = to_parameters(cfg)
    for bearing, f in (frequencies or {}).items():
        flat.update({f"{FREQUENCIES_PREFIX}.{bearing}.{k}": float(v)
                     for k, v in f.as_dict().items() if v is not None})
    return schema.dump_yaml({node_name: {"ros__parameters": unflatten(flat)}})


def frequencies_from_yaml(text: str, node_name: str = NODE_NAME
                          ) -> dict[str, CharacteristicFrequencies]:
    """The ``characteristic_frequencies`` of a :func:`to_yaml` text ({bearing: frequencies};
    {} if it has none). ConfigError if the text is not one, or an entry lacks a line or has a
    bad value."""
    try:
        doc = load_yaml(text)
    except yaml.YAMLError as e:
        raise ConfigError(f"configuration text is not valid YAML: {schema.yaml_reason(e)}") \
            from None
    flat = params_from_document(doc, "configuration text", node_name)
    entries: dict[str, dict[str, Any]] = {}
    for name, value in flat.items():
        if name.startswith(FREQUENCIES_PREFIX + "."):
            bearing, _, key = name[len(FREQUENCIES_PREFIX) + 1:].rpartition(".")
            if key in FREQUENCY_KEYS:
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise ConfigError(f"configuration text: '{name}' = {value!r:.40}: must be "
                                      "a number")
                entries.setdefault(bearing, {})[key] = value
    out = {}
    for bearing, entry in entries.items():
        try:
            out[bearing] = CharacteristicFrequencies.from_dict(entry)
        except KeyError as e:
            raise ConfigError(f"parameter '{FREQUENCIES_PREFIX}.{bearing}.{e.args[0]}' is "
                              "missing") from None
        except (TypeError, ValueError) as e:
            raise ConfigError(f"parameter '{FREQUENCIES_PREFIX}.{bearing}': {e}") from None
    return out


def config_from_yaml(text: str, node_name: str = NODE_NAME) -> SpindleConfig:
    """Inverse of :func:`to_yaml` (e.g. a recorded ``spindle_config`` message)."""
    try:
        doc = load_yaml(text)
    except yaml.YAMLError as e:
        raise ConfigError(f"configuration text is not valid YAML: {schema.yaml_reason(e)}") \
            from None
    return parse_parameters(params_from_document(doc, "configuration text", node_name))

