"""The recognizer's decisions (§5): what it tells the controller about a pad frame."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Event", "EVENT_KINDS", "DECISION_KINDS"]

EVENT_KINDS = ("start", "rejected", "warp", "research", "switch", "end")
#: the kinds that commit to an action label (what evaluation counts)
DECISION_KINDS = ("start", "switch")


@dataclass(frozen=True, kw_only=True)
class Event:
    """A recognizer decision about pad frame ``frame``.

    ``kind``: ``start`` (a new action), ``rejected`` (the quiet template won),
    ``warp`` (new timewarp rate), ``research`` (a mismatch re-search kept the
    action, realigned and/or re-warped), ``switch`` (the re-search chose another
    database action), ``end`` (the database segment is over and the user quiet,
    or the re-search found quiet standing).
    ``take_frame``: database pad frame aligned with ``frame`` (fractional under a
    warp); ``warp_rate``: database frames per pad frame; ``distance``: the
    search's distance for search events (eq. 2 for the default matcher; with
    ``label_neighbours`` > 1 the chosen label's score, the mean of its nearest
    templates' distances), eq. 2 at the current alignment otherwise;
    ``normalized``: ``D / (s_i + s_i')`` (``MonitorParams.normalizer``);
    ``activity``: ``s_i``; ``decided_at``: the newest pad frame when the
    decision was made (``frame + k``); ``runner_up``: the nearest template of
    another label and its distance (search events; the next label's score with
    ``label_neighbours`` > 1). A deferred ``start`` (``OnsetParams.max_defer``)
    is about a frame after the trigger, its ``take_frame`` aligned with that frame.
    """

    frame: int
    kind: str
    label: str
    take_id: str | None
    take_frame: float | None
    warp_rate: float
    distance: float
    normalized: float
    activity: float
    decided_at: int
    runner_up: str = ""
    runner_up_distance: float = float("inf")

    @property
    def is_decision(self) -> bool:
        return self.kind in DECISION_KINDS
