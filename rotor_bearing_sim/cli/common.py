"""What every command-line tool shares: ``--config FILE`` (or the name of a shipped
configuration), ``-p NAME:=VALUE`` overrides, JSON output, and the exit codes: 0 success, 1 a
run-time failure (divergence, no equilibrium), 2 a usage or configuration error (bad argument,
bad parameter, bad or missing input file), each error one line on stderr, never a traceback.
An interrupted run (Ctrl-C, SIGTERM) exits 128 + the signal number, having removed what it had
half written."""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import sys
import tempfile
import threading
from typing import Callable

import numpy as np

from ..config import ConfigError, SpindleConfig, load_config, shipped_config, shipped_names
from ..errors import (
    EXIT_FAILURE,
    EXIT_USAGE,
    InputError,
    NonFiniteOutput,
    RunFailure,
    UsageError,
)
from ..nodes.stop_request import SIGNALS as STOP_SIGNALS

#: the arrays of a run may take at most this fraction of the physical memory
MEMORY_FRACTION = 0.5
#: a negative number as an argument value, scientific notation and inf/nan included
NEGATIVE_NUMBER = re.compile(r"^-(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf|infinity|nan)$",
                             re.IGNORECASE)


def check_finite(arrays: dict[str, np.ndarray], t: np.ndarray | None = None) -> None:
    """NonFiniteOutput naming the first float array of ``arrays`` with a NaN or infinite
    value (and, given the sample times ``t``, when it first appears), before it is written."""
    for name, values in arrays.items():
        values = np.asarray(values)
        if values.dtype.kind != "f" or values.size == 0:
            continue
        bad = ~np.isfinite(values)
        if bad.any():
            row = int(np.argmax(bad.reshape(len(values), -1).any(axis=1))) if values.ndim else 0
            when = (f" from t = {t[row]:.6g} s" if t is not None and values.ndim
                    and len(values) == len(t) else "")
            raise NonFiniteOutput(f"{name}: {int(bad.sum())} NaN or infinite values{when}; "
                                  "nothing written")


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error message, and negative numbers in any notation
    (``-5e2``, ``-inf``) taken as values, not options."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse has no public setting for what a negative number looks like; its private
        # pattern (CPython 3.10-3.14) is replaced here only, and only where it exists: without
        # it, negative numbers in plain notation still parse (test/test_library_hooks.py)
        if isinstance(getattr(self, "_negative_number_matcher", None), re.Pattern):
            self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message: str):  # noqa: D401 - argparse API
        raise UsageError(message)


def parser(prog: str, description: str, config: bool = True) -> Parser:
    p = Parser(prog=prog, description=description)
    if config:
        names = ", ".join(shipped_names()) or "none installed"
        p.add_argument("--config", metavar="FILE",
                       help="ROS 2 parameters file, or the name of a shipped configuration "
                            f"({names}) when no such file exists (default: the embedded "
                            "grinding spindle)")
        p.add_argument("-p", "--param", dest="params", action="append", default=[],
                       metavar="NAME:=VALUE", help="override one parameter (repeatable)")
    return p


def config_file(text: str) -> str:
    """The parameters file ``--config`` names: an existing path, else a shipped configuration
    of that name (``grinding_spindle`` or ``grinding_spindle.yaml``); UsageError if neither."""
    if os.path.exists(text):
        return text
    if text and os.path.basename(text) == text:
        try:
            return shipped_config(text)
        except ConfigError:
            pass
    raise UsageError(f"argument --config {text!r}: no such file, nor a shipped configuration "
                     f"({', '.join(shipped_names()) or 'none installed'})")


def config_from_args(args: argparse.Namespace) -> SpindleConfig:
    path = None if args.config is None else config_file(args.config)
    return load_config(path, args.params)


def finite_float(text: str) -> float:
    """argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not np.isfinite(value):
        raise argparse.ArgumentTypeError(f"not finite: {text!r}")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = finite_float(text)
    if value <= 0.0:
        raise argparse.ArgumentTypeError(f"{value:g}: must be positive")
    return value


def sample_count(option: str, duration_s: float, rate_hz: float, bytes_per_sample: float,
                 disk: str | None = None) -> int:
    """The samples of a run of ``duration_s`` at ``rate_hz``; UsageError naming ``option`` if
    that is less than one sample, or if their arrays (``bytes_per_sample`` each) would take
    more than MEMORY_FRACTION of the physical memory or, given ``disk`` (a directory), more
    than its free space."""
    n = int(round(duration_s * rate_hz))
    if n < 1:
        raise UsageError(f"{option} {duration_s:g}: shorter than one sample at {rate_hz:g} Hz")
    need = n * bytes_per_sample
    limit = MEMORY_FRACTION * os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    if need > limit:
        raise UsageError(f"{option} {duration_s:g}: {n} samples need {need / 1e9:.3g} GB of "
                         f"arrays, more than {limit / 1e9:.3g} GB (half the memory); shorten "
                         "the run or lower the sample rate")
    if disk is not None and need > shutil.disk_usage(disk).free:
        raise UsageError(f"{option} {duration_s:g}: {n} samples need about {need / 1e9:.3g} "
                         f"GB, more than the {shutil.disk_usage(disk).free / 1e9:.3g} GB free "
                         f"in {disk}")
    return n


def output_file(option: str, path: str) -> str:
    """Check that ``path`` can be written as a file (not empty, not a directory, in an
    existing writable directory); UsageError naming ``option`` otherwise. Returns its
    directory."""
    if not path:
        raise UsageError(f"{option} '': an empty file name")
    if os.path.isdir(path):
        raise UsageError(f"{option} {path}: is a directory")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"{option} {path}: directory {folder} does not exist")
    writable_dir(option, folder)
    return folder


def writable_dir(option: str, folder: str) -> None:
    """UsageError naming ``option`` unless a file can be created in ``folder`` (tried, so a
    read-only file system is caught too)."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as e:
        raise UsageError(f"{option}: directory {folder} is not writable ({e.strerror})") \
            from None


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


class Terminated(BaseException):
    """SIGTERM arrived: unwinds like Ctrl-C (no ``except Exception`` stops it), so that
    half-written files are removed."""


#: signals received during :func:`run` (their exception may have been swallowed: a signal
#: handled while C code calls back into Python, as numba's compiler does, raises into that
#: callback, which only prints it)
_received: list[int] = []


def _terminate(signum, frame):
    _received.append(signum)
    raise Terminated()


def _interrupt(signum, frame):
    _received.append(signum)
    raise KeyboardInterrupt()


def check_signals() -> None:
    """Raise what a SIGINT or SIGTERM received during :func:`run` should have raised, in case
    its exception was lost in a C callback; long loops call it between their steps."""
    if signal.SIGTERM in _received:
        raise Terminated()
    if signal.SIGINT in _received:
        raise KeyboardInterrupt()


def run(prog: str, body: Callable[[], int | None]) -> int:
    """Run a CLI body. An :class:`~rotor_bearing_sim.errors.InputError` (bad input: argument,
    configuration, input file) becomes one line on stderr and exit code 2, a
    :class:`~rotor_bearing_sim.errors.RunFailure` (divergence, no equilibrium, a node failing)
    one line and exit code 1. Ctrl-C exits 130, SIGTERM 143 (the usual 128 + the signal
    number), a closed pipe 0, all without a traceback."""
    main_thread = threading.current_thread() is threading.main_thread()
    previous, mask = {}, None
    if main_thread:
        _received.clear()
        previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, _terminate)}
        # Python's own handler, or none: SIGINT ignored from the start, as a non-interactive
        # shell starts a background job (`cmd &` in a script, CI runners), would let Ctrl-C
        # pass unnoticed; the nodes stop on it too. A caller's own handler is kept.
        if signal.getsignal(signal.SIGINT) in (signal.default_int_handler, signal.SIG_IGN,
                                               signal.SIG_DFL):
            previous[signal.SIGINT] = signal.signal(signal.SIGINT, _interrupt)
        mask = signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)  # blocked by a parent
    try:
        code = body() or 0
        check_signals()  # a stop request swallowed on the way: the run was still interrupted
        return code
    except RunFailure as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_FAILURE
    except InputError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return 128 + signal.SIGINT
    except Terminated:
        return 128 + signal.SIGTERM
    except BrokenPipeError:  # e.g. `spindle_modes --json | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if mask is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
