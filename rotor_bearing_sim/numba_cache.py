"""Where numba caches the compiled kernels: one directory for every way of running the package
(Makefile, tests, console scripts, ``ros2 run``, a pip install), set before a kernel is compiled.

Importing this module (the model package does, before any kernel module) sets
``NUMBA_CACHE_DIR``, unless the user set it, to::

    $XDG_CACHE_HOME/rotor_bearing_sim/numba/<key>      (XDG_CACHE_HOME default ~/.cache)

``<key>`` is a hash of the sources of the model modules that define compiled (``@njit``)
functions or intrinsics (``@intrinsic``, compiled into the kernels that use them), and of the
options they are compiled with (``kernel_options.py``).
numba checks only the timestamp of a cached function's own file, not of the kernels inlined
into it from another, so a changed kernel must change the directory. If the directory cannot
be created, ``NUMBA_CACHE_DIR`` is left unset and numba picks its own place (``__pycache__``).
``python -m rotor_bearing_sim.numba_cache`` prints the directory.
"""
from __future__ import annotations

import hashlib
import os
import re
import sys
from pathlib import Path
from typing import Mapping, MutableMapping

ENV = "NUMBA_CACHE_DIR"
MODEL_DIR = Path(__file__).resolve().parent / "model"
#: a compiled function or an intrinsic, decorated or wrapped, under any module path
_COMPILES = re.compile(rb"(?:^\s*@|=\s*)(?:[\w.]*\.)?(?:n?jit|intrinsic)\b", re.MULTILINE)
#: the options every kernel is compiled with
_OPTIONS = "kernel_options.py"


def source_key(model_dir: Path = MODEL_DIR) -> str:
    """12 hex digits of a SHA-1 of every module in ``model_dir`` that defines a compiled
    (``@njit``) function or an intrinsic, and of the kernels' options (``kernel_options.py``)
    (name and text, in name order)."""
    digest = hashlib.sha1()
    for path in sorted(model_dir.glob("*.py")):
        text = path.read_bytes()
        if path.name == _OPTIONS or _COMPILES.search(text):
            digest.update(path.name.encode() + b"\0" + text + b"\0")
    return digest.hexdigest()[:12]


def default_dir(environ: Mapping[str, str] = os.environ) -> Path:
    """The cache directory for the current sources under the user's cache directory."""
    base = environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "rotor_bearing_sim" / "numba" / source_key()


def configure(environ: MutableMapping[str, str] = os.environ) -> str | None:
    """Set ``NUMBA_CACHE_DIR`` in ``environ`` to :func:`default_dir` unless it is set; the
    directory in use (None: numba's own choice). numba reads the variable when it is imported
    and again when it compiles; if it is already imported, its configuration is reloaded so
    that the kernels decorated from now on use the directory."""
    if environ.get(ENV):
        return environ[ENV]
    path = default_dir(environ)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    if not os.access(path, os.W_OK):
        return None
    environ[ENV] = str(path)
    if environ is os.environ and "numba" in sys.modules:
        from numba.core import config

        config.reload_config()
    return str(path)


CACHE_DIR = configure()

if __name__ == "__main__":
    print(CACHE_DIR or "(numba's default: __pycache__ next to the sources)")
