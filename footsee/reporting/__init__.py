"""footsee.reporting: what the figures, tables, notebooks and the demo report, as library code.

* :mod:`~footsee.reporting.recognition` -- recognition runs that keep each take's features, events
  and activity; the §7 rate tables; matcher comparisons; a moment for Fig. 6
* :mod:`~footsee.reporting.takes` -- motions on the simulated pad (procedural or real HDM05), the
  frames that show the footwork, the real F-Scan recording
* :mod:`~footsee.reporting.sweeps` -- sweeps over look-ahead / look-back / threshold and pad density
  and rate (§5, §8)

These sit on top of the pipeline, beside :mod:`footsee.viz` (which draws them).
"""
