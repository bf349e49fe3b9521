"""What every command-line tool shares: ``--config FILE``, ``-p NAME:=VALUE`` overrides, JSON
output, and one clear error line with exit code 2 for bad input (never a traceback)."""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Callable, Sequence

import numpy as np

from ..config import ConfigError, SpindleConfig, load_config

EXIT_USAGE = 2


class UsageError(Exception):
    """A bad argument; the message names it."""


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error message."""

    def error(self, message: str):  # noqa: D401 - argparse API
        raise UsageError(message)


def parser(prog: str, description: str, config: bool = True) -> Parser:
    p = Parser(prog=prog, description=description)
    if config:
        p.add_argument("--config", metavar="FILE",
                       help="ROS 2 parameters file (default: the embedded grinding spindle)")
        p.add_argument("-p", "--param", dest="params", action="append", default=[],
                       metavar="NAME:=VALUE", help="override one parameter (repeatable)")
    return p


def config_from_args(args: argparse.Namespace) -> SpindleConfig:
    return load_config(args.config, args.params)


def finite_float(text: str) -> float:
    """argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"not finite: {text!r}")
    return value


def to_jsonable(obj):
    if isinstance(obj, dict):
        return {k: to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def print_json(obj) -> None:
    json.dump(to_jsonable(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


def run(prog: str, body: Callable[[], int | None], errors: Sequence[type] = ()) -> int:
    """Run a CLI body; ConfigError, UsageError and the given error types become one line on
    stderr and exit code 2. Ctrl-C exits 130 and a closed pipe 0, without a traceback."""
    try:
        return body() or 0
    except (UsageError, ConfigError, *errors) as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `spindle_modes --json | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
