"""The workbench's interactive tools, in one namespace: the recognition explorer and the labelling tool.

:mod:`footsee.viz.explorer` (notebook 06), :mod:`footsee.viz.labeller`
(notebook 08) and what they share, :mod:`footsee.viz.scrub`; the player
(notebook 09) is :mod:`footsee.viz.player`.
"""

from __future__ import annotations

from ..runs import active_runs
from .explorer import Explorer, ExplorerControls, ExplorerResult, ViewInfo
from .labeller import LABELLER_FEATURES, Labeller, LabellerControls, Mark, label_options, tile_segments
from .scrub import recognized_at, truth_at

__all__ = [
    "ExplorerResult",
    "ViewInfo",
    "ExplorerControls",
    "Explorer",
    "Mark",
    "LabellerControls",
    "Labeller",
    "LABELLER_FEATURES",
    "active_runs",
    "tile_segments",
    "label_options",
    "recognized_at",
    "truth_at",
]
