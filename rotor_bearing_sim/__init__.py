"""rotor_bearing_sim: a ROS 2 digital twin of a spindle on angular contact ball bearings.

The physics lives in :mod:`rotor_bearing_sim.model` (no ROS import); :mod:`.config` is the one
configuration schema; :mod:`.nodes` and :mod:`.cli` are thin adapters.
"""
__version__ = "0.1.0"
