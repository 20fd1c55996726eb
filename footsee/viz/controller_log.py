"""The one place the viewers read the online controller: what a session's run logs, in the player's terms.

The player shows what the controller (:func:`footsee.controller.run`, §5-§6)
did with a session: the avatar's 60 Hz motion and the decision log. This
adapter is the only code of :mod:`footsee.viz` that touches the controller's
API -- :func:`footsee.controller.run` and its :class:`~footsee.controller.ControllerRun`
(``motion()``, ``decision_table()``, ``look_ahead``, ``pad_rate``, ``rate``)
-- so a change there is one edit here.

Clocks (§5): pad frame ``i`` covers ``[i/12, (i+1)/12)`` s; the controller's
output frames ``5 i .. 5 i + 4`` show the user's motion during pad frame ``i``
and are emitted ``(k + 2) / 12`` s after it began (the fixed latency). The
player shows the avatar's frame ``5 i`` beside the user's frame ``5 i``: the
same moment, as the paper's video shows the user delayed by the latency.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SessionLog", "drive", "session_log"]


@dataclass(frozen=True, eq=False)
class SessionLog:
    """What the player reads of one controller run.

    ``positions``: the avatar's world joint positions ``(T, J, 3)`` at
    ``rate`` (60 Hz), frame ``m`` showing the moment of pad frame ``m // ratio``;
    ``decisions``: the decision log (one row per recognizer event: ``frame``,
    ``kind``, ``label``, ``action``, ``emit_time`` ...); ``latency``: seconds
    from the start of a pad frame to the emission of its motion frames.
    """

    skeleton: object
    positions: np.ndarray
    rate: float
    pad_rate: float
    look_ahead: int
    latency: float
    decisions: object
    n_pad_frames: int

    @property
    def ratio(self) -> int:
        """Motion frames per pad frame (5 at 60 / 12 Hz)."""
        return int(round(self.rate / self.pad_rate))

    def pose(self, pad_frame: int) -> np.ndarray:
        """The avatar's joint positions ``(J, 3)`` showing pad frame ``pad_frame``."""
        m = int(np.clip(int(pad_frame) * self.ratio, 0, len(self.positions) - 1))
        return self.positions[m]


def session_log(run) -> SessionLog:
    """A :class:`SessionLog` of a :class:`footsee.controller.ControllerRun`."""
    motion = run.motion()
    return SessionLog(skeleton=run.skeleton, positions=motion.positions(), rate=float(run.rate),
                      pad_rate=float(run.pad_rate), look_ahead=int(run.look_ahead),
                      latency=(int(run.look_ahead) + 2) / float(run.pad_rate), decisions=run.decision_table(),
                      n_pad_frames=int(run.n_pad_frames))


def drive(db, model, frames, params=None) -> SessionLog:
    """Run the online controller over pad ``frames`` with ``model`` built on ``db``; its :class:`SessionLog`.

    ``model``: a :class:`footsee.pipeline.FootSeeModel` (or a recognition
    model); ``params``: :class:`footsee.controller.ControllerParams`.
    """
    from .. import controller

    return session_log(controller.run(db, model, frames, params))
