"""Tekscan ASCII exports (F-Scan in-shoe insoles, MatScan/walkway mats).

The export (``.asf`` here -- not the ASF skeleton format) is a text file:

* header lines ``KEY value`` (``ROWS 60``, ``ROW_SPACING 5.08 mm``,
  ``SECONDS_PER_FRAME 0.032``, ``UNITS KPa`` ...), one ``COMMENTS:`` line
  followed by free text lines, and the line ``ASCII_DATA @@``;
* then per frame a line ``Frame N`` and ``ROWS`` lines of ``COLS``
  comma-separated values, frames separated by blank lines; ``B`` marks a
  sensel outside the insole outline (read as NaN);
* a closing ``@@`` line.

Orientation: F-Scan exports put the toes in row 0 and, seen from above, the
foot's left side in column 0 (checked on the shared recording: heel strike
loads rows 50-57, toe-off rows 15-20; the left foot's lateral border is in the
low columns), which is the project's pad orientation (row 0 front, column 0
the user's left), so rows and columns are kept as stored.

Units convert at this boundary: spacings to metres, pressures to kPa (KPa,
MPa, PSI, mmHg, N/cm^2, kg/cm^2); any other ``UNITS`` (``Raw``) gives a field
with ``unit="unknown"`` and the values as stored.

Plausible ranges (:mod:`footsee.io.limits`): ROWS and COLS 1..4,096 (at most
2**22 sensels), spacings 0.1 mm..0.1 m, SECONDS_PER_FRAME 1e-4..10 s, values
0..100,000 kPa once converted, at most 1 GiB of values in all.

Modules: :mod:`.header`, :mod:`.reader`, :mod:`.writer` and :mod:`.artefacts`
(the right-foot recording's line artefacts).
"""

from __future__ import annotations

from .artefacts import line_artefact_mask, zero_line_artefacts
from .header import REQUIRED_KEYS, TekscanHeader, read_tekscan_header
from .reader import read_tekscan
from .writer import write_tekscan

__all__ = [
    "TekscanHeader",
    "read_tekscan",
    "read_tekscan_header",
    "write_tekscan",
    "line_artefact_mask",
    "zero_line_artefacts",
    "REQUIRED_KEYS",
]
