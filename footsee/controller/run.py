"""A whole session's output: :class:`ControllerRun` (frames as arrays, the logs, tables, the avatar's Motion)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import ValidationError
from ..features import FeatureSet
from ..motion import Motion
from .frames import FrameBlock

__all__ = ["ControllerRun"]

_FEET = ("left", "right")


@dataclass(frozen=True, eq=False)
class ControllerRun:
    """A whole session: every output frame (a :class:`FrameBlock`); the decision, gap, transition and IK logs.

    ``dropped``: records a bounded :class:`~footsee.controller.Recorder` let
    go, per log (all zero for :func:`~footsee.controller.run`).
    """

    frames: FrameBlock
    decisions: tuple
    gaps: tuple
    transitions: tuple
    step_fixes: tuple
    skeleton: object
    rate: float
    pad_rate: float
    look_ahead: int
    pad_offset: np.ndarray | None
    n_pad_frames: int
    dropped: dict | None = None

    def session_frames(self) -> FrameBlock:
        """The frames that show the session (``pad_frame >= 0``), without the pre-roll."""
        return self.frames[self.frames.pad_frame >= 0]

    def motion(self, include_preroll: bool = False, name: str = "avatar") -> Motion:
        """The avatar's motion at 60 Hz; frame ``m`` is output index ``m`` (unless ``include_preroll``)."""
        fr = self.frames if include_preroll else self.session_frames()
        if not len(fr):
            raise ValidationError("ControllerRun.motion: no frames")
        return Motion(self.skeleton, Rotation.from_quat(fr.quats), fr.root, self.rate, name=name)

    def frame_table(self):
        """One row per output frame (index, pad frame, times, source, mode, label, transition weight)."""
        import pandas as pd

        f = self.frames
        take_frame = [None if np.isnan(v) else float(v) for v in f.take_frame]
        return pd.DataFrame({"index": f.index, "pad_frame": f.pad_frame, "emit_time": f.emit_time,
                             "display_time": f.display_time, "source": list(f.source), "take": list(f.take),
                             "take_frame": take_frame, "mode": list(f.mode), "label": list(f.label),
                             "transition": f.transition})

    def decision_table(self):
        """The decision log as a DataFrame (one row per recognizer event)."""
        import pandas as pd

        cols = ["frame", "decided_at", "kind", "label", "take", "take_frame", "warp_rate", "distance",
                "normalized", "activity", "action", "output_index", "emit_time"]
        rows = []
        for d in self.decisions:
            e = d.event
            rows.append({"frame": e.frame, "decided_at": e.decided_at, "kind": e.kind, "label": e.label,
                         "take": e.take_id, "take_frame": e.take_frame, "warp_rate": e.warp_rate,
                         "distance": e.distance, "normalized": e.normalized, "activity": e.activity,
                         "action": d.action, "output_index": d.output_index,
                         "emit_time": (e.frame + self.look_ahead + 2) / self.pad_rate})
        return pd.DataFrame(rows, columns=cols)

    def gap_table(self):
        import pandas as pd

        return pd.DataFrame([{"pad_frame": g.pad_frame, "reason": g.reason, "detail": g.detail,
                              "substitute": g.substitute} for g in self.gaps],
                            columns=["pad_frame", "reason", "detail", "substitute"])

    def ankle_drift(self, features: FeatureSet) -> np.ndarray:
        """Per pad frame and foot, the distance (m) between the user's pressure ankle and the avatar's.

        The avatar's ankle is taken at output frame ``5 i + 2`` (the middle of
        pad frame ``i``), the user's is ``features.ankle[i]`` plus the run's
        pad offset; NaN where the foot is not in full contact or the offset is
        unknown.
        """
        m = self.motion()
        T = min(len(features), m.n_frames // 5)
        out = np.full((len(features), 2), np.nan)
        if self.pad_offset is None or T == 0:
            return out
        sk = m.skeleton
        pos = m.positions()
        idx = np.arange(T) * 5 + 2
        idx = np.minimum(idx, m.n_frames - 1)
        for f, side in enumerate(_FEET):
            av = pos[idx, sk.role("ankle", side)][:, [0, 2]]
            us = features.ankle[:T, f] + self.pad_offset[f]
            d = np.linalg.norm(av - us, axis=1)
            out[:T, f] = np.where(features.ankle_valid[:T, f], d, np.nan)
        return out
