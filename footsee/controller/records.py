"""What the controller logs: decisions, gaps, transitions, step fixes; the :class:`Output` of one step.

The logs are not part of the controller's state: each :func:`~footsee.controller.step`
returns the records it made with its frames (an :class:`Output`), so the state
stays the same size however long the session runs. Whoever drives the
controller keeps them, writes them out or drops them; :class:`Recorder`
collects them, all or the most recent ``max_records`` of each log.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from ..faults import FAULTS
from ..recognition import Event
from .frames import FrameBlock

__all__ = ["MODES", "GAP_REASONS", "Decision", "Gap", "StepFix", "TransitionRecord", "Output", "Recorder"]

#: What an output frame shows.
MODES = ("hold", "idle", "action", "rule")
#: Why a pad frame was not used as it came: a sensor fault (:data:`footsee.faults.FAULTS`), stuck
#: sensels masked, a frame arriving late, a faulty timestamp, or a stage refusing it.
GAP_REASONS = FAULTS + ("stuck", "late", "timestamp", "features", "recognition")


@dataclass(frozen=True)
class Decision:
    """A recognizer event and what the controller did with it.

    ``action``: ``"transition"`` (into a database take), ``"rule"`` (into an
    association rule's motion), ``"warp"`` (new rate, small realignment
    absorbed), ``"realign"`` (a jump in the same take, as a transition),
    ``"idle"`` (back to quiet standing), ``"none"`` (logged only).
    ``output_index``: the first output frame it affects (``5 * event.frame``).
    """

    event: Event
    action: str
    output_index: int


@dataclass(frozen=True)
class Gap:
    """A pad frame that was not used as it came: ``reason`` in :data:`GAP_REASONS`.

    ``substitute``: ``"last-good"`` (the last good pad frame was repeated),
    ``"quiet-mean"`` (the recognizer got the quiet-standing mean),
    ``"masked"`` (stuck sensels read 0; logged when their number changes) or
    ``"dropped"`` (a late frame: its slot was already filled).
    """

    pad_frame: int
    reason: str
    detail: str
    substitute: str


@dataclass(frozen=True)
class StepFix:
    """A step landing corrected with the two-leg IK (§6.1).

    Made while rendering pad frame ``pad_frame``, from the user's landing seen
    at pad frame ``user_frame``; ``take_frame``: the database touchdown (motion
    frame of the take); ``c``: the wanted planar correction (x, z), metres;
    ``applied``: what the IK could apply (the rest is the IK's remainder).
    """

    pad_frame: int
    user_frame: int
    foot: str
    take_frame: int
    c_x: float
    c_z: float
    applied_x: float
    applied_z: float


@dataclass(frozen=True)
class TransitionRecord:
    """One displacement-mapped transition: where, from what, to what, how large.

    ``max_angle``: largest joint angle of the displacement (radians); the
    frame-to-frame change it adds is at most ``EASE_MAX_SLOPE * max_angle /
    length`` (:func:`footsee.editing.blend.displacement_map`).
    """

    output_index: int
    pad_frame: int
    from_source: str
    to_source: str
    max_angle: float
    length: int


@dataclass(frozen=True, eq=False)
class Output:
    """What one call of :func:`~footsee.controller.step` (or :func:`~footsee.controller.finish`) gives.

    ``frames``: the 60 Hz frames emitted (a :class:`FrameBlock`; iterating an
    Output iterates them, ``len`` counts them); the records made meanwhile:
    ``decisions``, ``gaps``, ``transitions``, ``step_fixes``.
    """

    frames: FrameBlock
    decisions: tuple = ()
    gaps: tuple = ()
    transitions: tuple = ()
    step_fixes: tuple = ()

    def __iter__(self):
        return iter(self.frames)

    def __len__(self) -> int:
        return len(self.frames)

    @staticmethod
    def join(outputs, n_joints: int) -> "Output":
        """Several outputs as one (frames concatenated, records in order)."""
        outs = list(outputs)
        if len(outs) == 1:
            return outs[0]
        return Output(FrameBlock.concat([o.frames for o in outs], n_joints),
                      sum((o.decisions for o in outs), ()), sum((o.gaps for o in outs), ()),
                      sum((o.transitions for o in outs), ()), sum((o.step_fixes for o in outs), ()))


class Recorder:
    """Collects the outputs of a stream: frames (optional) and the four logs (all, or the newest ``max_records``).

    A mutable helper for whoever drives the controller (the controller's own
    state stays immutable and bounded). ``keep_frames=False`` keeps no frames
    (a live loop hands them to a display); ``max_records`` bounds every log,
    the oldest records dropped first (``dropped`` counts them per log).
    """

    LOGS = ("decisions", "gaps", "transitions", "step_fixes")

    def __init__(self, keep_frames: bool = True, max_records: int | None = None) -> None:
        if max_records is not None and max_records < 0:
            raise ValueError(f"Recorder: max_records must be >= 0 or None, got {max_records}")
        self.keep_frames = keep_frames
        self.max_records = max_records
        self.blocks: list[FrameBlock] = []
        self.logs = {name: deque(maxlen=max_records) for name in self.LOGS}
        self.dropped = dict.fromkeys(self.LOGS, 0)
        self.n_frames = 0

    def add(self, output: Output) -> Output:
        """Record one output; returns it."""
        if self.keep_frames and len(output.frames):
            self.blocks.append(output.frames)
        self.n_frames += len(output.frames)
        for name in self.LOGS:
            recs = getattr(output, name)
            log = self.logs[name]
            if self.max_records is not None:
                self.dropped[name] += max(0, len(log) + len(recs) - self.max_records)
            log.extend(recs)
        return output

    def frames(self, n_joints: int) -> FrameBlock:
        return FrameBlock.concat(self.blocks, n_joints)

    def records(self, name: str) -> tuple:
        return tuple(self.logs[name])
