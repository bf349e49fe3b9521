# An example study for spindle_dataset: no spall and an outer-race spall of three depths on the
# left bearing, at two speeds, each with three random preloads of the two bearings: 4 × 2 × 3 =
# 24 cases of 2 s. Parameter names are the configuration schema's dotted names (see the
# README's parameter tables); `spindle_dataset example_study --out DIR` finds this file by name.
base: grinding_spindle          # a parameters file (relative to this file) or a shipped name
duration: 2.0                   # s recorded per case
settle: 0.2                     # s simulated first and discarded (start-up transient)
signals: [accelerometers, bearing_loads]
analysis: indicators            # per accelerometer: RMS, peak, crest, kurtosis (or envelope:
                                # also the monitor's fault levels and status, ~2× the simulation)
seed: 1                         # each case's faults.seed is drawn from it and the case index
fixed:
  bearings.left.faults.cage_slip: 0.01
  bearings.left.faults.outer_race.width: 1.0e-3
vary:
  bearings.left.faults.outer_race.depth: [0.0, 5.0e-6, 1.0e-5, 2.0e-5]
  speed_rpm: [1000.0, 3000.0]
random:
  count: 3
  seed: 7
  ranges:
    bearings.left.preload: [70.0, 130.0]
    bearings.right.preload: [70.0, 130.0]
