"""The paper reproduction as a library (ROS-free; only :mod:`.fault_report` draws).

- :mod:`.paper`: the paper's numbers, typed once (Tables 8-10, the values quoted with Figs 6,
  7, 11 and 12, Table 5, the cases of Section 3.4.2) and the tolerances of the checks.
- :mod:`.cases`: the configurations the items run and the analysis settings the paper leaves
  open (record lengths, visibility of a spectral line, sweep grids).
- :mod:`.items`: one function per item (``tables``, ``fig6``, ``fig7``, ``fig8``, ``figs9_11``,
  ``figs12_13``, ``campbell``, and ``faults`` of :mod:`.fault_signatures`; :data:`items.ITEMS`
  in report order), each returning a frozen result with our numbers, the paper's (or the
  theory's), the errors, every check's verdict and the arrays the figures need.
- :mod:`.fault_signatures`: the bearing-fault item (``faults``: envelope spectra of the
  housing accelerometer, healthy and with each spall, as the monitoring library analyses them,
  against the fault frequencies at α_p; Wardle's waviness rules; K22 over a spall), on the
  runs of :mod:`.fault_runs` (shared with the fault tests).
- :mod:`.checks`: the verdicts (Comparison, Check, the summary of a list of checks);
  :mod:`.lines`: which named lines a spectrum shows; :mod:`.text`: number formats.

- :mod:`.markdown`: a report section and its Markdown tables; :mod:`.fault_report`: the
  bearing-fault section's Markdown and figures (its prose takes the monitor's defaults).

``spindle_reproduce`` writes the Markdown report and the figures of the other items from these
results; the general studies they use are :mod:`rotor_bearing_sim.model.studies`.
"""
