"""The ROS-free model core: bearings, rotor, static equilibrium, modal analysis, dynamics,
spectra. Import it in a notebook::

    from rotor_bearing_sim.config import load_config
    from rotor_bearing_sim.model import Rotor, modal_analysis
    rotor = Rotor(load_config())          # the embedded grinding spindle (Table 6)
    modal_analysis(rotor, 1000.0).frequencies_hz

Submodules: ``kernel`` (the compiled bearing force, with the faults' ball offsets),
``faults`` (the kernel's fault tables, cage slip),
``dynamics`` (``Simulator``, the RK4 integrator), ``spectra`` (amplitude spectra, peaks,
characteristic lines), ``studies`` (the paper's sweeps: ``preload_sweep``,
``campbell_diagram``, ...).

The compiled kernels are cached in the directory :mod:`rotor_bearing_sim.numba_cache` sets,
imported here before any kernel module.
"""
from .. import numba_cache  # noqa: F401  (sets NUMBA_CACHE_DIR before a kernel is compiled)
from ..frequencies import CharacteristicFrequencies
from .bearing import Bearing
from .equilibrium import (
                          EquilibriumError,
                          bearing_displacement,
                          quasi_linear_equilibrium,
                          static_equilibrium,
)
from .modal import ModalResults, campbell, eq68_frequencies, modal_analysis
from .rotor import Rotor, shaft_speed

__all__ = ["Bearing", "CharacteristicFrequencies", "EquilibriumError", "ModalResults", "Rotor",
           "bearing_displacement", "campbell", "eq68_frequencies", "modal_analysis",
           "quasi_linear_equilibrium", "shaft_speed", "static_equilibrium"]
