"""The configurations shipped with the package (``config/*.yaml``) and where they are found:
the ament index, the source tree, or the share directory of a pip install."""
from __future__ import annotations

import os
import sysconfig

from ..schema import ConfigError

#: where the shipped configurations are installed, below an install prefix
SHIPPED_SHARE = os.path.join("share", "rotor_bearing_sim", "config")
_SOURCE_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def shipped_config_dirs() -> list[str]:
    """Where the shipped configurations may be, in the order they are looked up: the ament
    index share directory (colcon or apt install), the source tree's ``config/`` (editable
    install or checkout: the tree holding this package and its ``package.xml``), then
    ``<prefix>/share/rotor_bearing_sim/config`` of the install scheme (a pip wheel or sdist
    into a venv or the system) and of the user scheme (``pip install --user``)."""
    dirs = []
    try:
        from ament_index_python.packages import get_package_share_directory

        dirs.append(os.path.join(get_package_share_directory("rotor_bearing_sim"), "config"))
    except Exception:  # noqa: BLE001 - ament index absent or package not installed by colcon
        pass
    if os.path.isfile(os.path.join(_SOURCE_ROOT, "package.xml")):
        dirs.append(os.path.join(_SOURCE_ROOT, "config"))
    for scheme in (sysconfig.get_default_scheme(), sysconfig.get_preferred_scheme("user")):
        dirs.append(os.path.join(sysconfig.get_path("data", scheme), SHIPPED_SHARE))
    return list(dict.fromkeys(dirs))


def shipped_names() -> list[str]:
    """Names of the shipped configurations (``grinding_spindle``, ...), from the first
    directory of :func:`shipped_config_dirs` that holds any."""
    for d in shipped_config_dirs():
        names = sorted(f[:-5] for f in os.listdir(d) if f.endswith(".yaml")) \
            if os.path.isdir(d) else []
        if names:
            return names
    return []


def shipped_config(name: str) -> str:
    """Path of a configuration shipped with the package, by name (``grinding_spindle.yaml``
    or ``grinding_spindle``), wherever it was installed (:func:`shipped_config_dirs`)."""
    file = name if name.endswith(".yaml") else f"{name}.yaml"
    candidates = [os.path.join(d, file) for d in shipped_config_dirs()]
    if os.path.basename(file) == file:
        for c in candidates:
            if os.path.isfile(c):
                return c
    raise ConfigError(f"no shipped configuration '{name}' (the shipped ones are "
                      f"{', '.join(shipped_names()) or 'not installed'}; looked in "
                      f"{', '.join(shipped_config_dirs())})")
