"""``footsee sweep``: a grid of recognizer and pad settings over a protocol's folds, on Dask.

:mod:`.grid` (a :class:`~.grid.Setting`, the grid, a :class:`~.grid.Protocol`
of a database file and fold files, the cell key), :mod:`.cell` (one cell: a
pure function of setting and fold, the row it scores), :mod:`.runner` (the
sweep: cached cells, serial or on ``dask.distributed``, a tidy table) and
:mod:`.speed` (the 1-to-2-worker speed-up for ``footsee bench``).
"""

from .grid import Protocol, Setting, cell_key, make_grid
from .runner import run_sweep

__all__ = ["Protocol", "Setting", "cell_key", "make_grid", "run_sweep"]
