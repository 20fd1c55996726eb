"""``footsee bench``: the workbench's speed and scale figures, each beside a reference path in the same run.

One module per figure: :mod:`.features` (the compiled feature kernel against
its numpy reference, batch and streaming), :mod:`.pad_sim` (the compiled pad
simulator against its numpy engine), :mod:`.controller` (the online loop's
cost per pad frame), :mod:`.recognizer` (the recognizer's cost per pad frame
with the database 1x, 10x and 100x larger, :mod:`.scaled` builds those),
:mod:`.memory` (peak memory of ``footsee recognize`` on a long recording,
measured in a child process) and :mod:`.report` (the whole report, the JSON
of ``footsee bench --json``). Times are CPU seconds of this process
(``time.process_time``) unless a figure says otherwise, so that other
processes on a shared machine weigh less; ratios against the reference taken
in the same run are the figures that stay stable on a loaded machine.
"""

from .timing import best_cpu, per_call_ms

__all__ = ["best_cpu", "per_call_ms"]
