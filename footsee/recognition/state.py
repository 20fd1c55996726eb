"""The recognizer's state between two pad frames (§5): the buffered frames and what plays.

:class:`RecognizerState` is what :func:`~footsee.recognition.stream.step`
threads from frame to frame: the last frames with their activities, the
refractory count, a deferred trigger, and the :class:`Playback` of the
database action playing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import RecognitionModel
from .params import RecognitionParams

__all__ = ["Playback", "RecognizerState", "history_length"]


@dataclass(frozen=True)
class Playback:
    """The database action playing: which template and take, where in it (``p``) and how fast (``rate``).

    ``start``: the frame that triggered it; ``mismatch``: consecutive frames
    with a mismatch; ``hold``: frames waited past the segment's end;
    ``since_warp``: frames since the last warp fit.
    """

    template: int
    take: int
    label: str
    take_id: str
    segment_end: int
    p: float
    rate: float
    start: int
    mismatch: int = 0
    hold: int = 0
    since_warp: int = 0


def history_length(params: RecognitionParams) -> int:
    """Frames the state buffers: the warp fit's and the grown onset window's reach back, ``k`` ahead, the frame."""
    back = params.look_back + (params.max_defer if params.defers else 0)
    return max(back, params.warp_window) + params.look_ahead + 1


@dataclass(frozen=True, eq=False)
class RecognizerState:
    """The recognizer's whole state between two pad frames (small, immutable).

    ``frames``/``act``/``base``: the last :func:`history_length` feature
    vectors, their quiet activity ``s`` and their eq.-1 distance to ``mu``
    (newest last; before the first frame the buffer repeats frame 0, the same
    edge rule as :func:`~footsee.recognition.windows.feature_window`). ``n``:
    frames received so far. ``cooldown``: refractory frames left. ``play``:
    the action playing. ``pending``: the trigger frame of a deferred onset
    search (``OnsetParams.max_defer``).
    """

    model: RecognitionModel
    params: RecognitionParams
    n: int = 0
    frames: np.ndarray | None = None
    act: np.ndarray | None = None
    base: np.ndarray | None = None
    cooldown: int = 0
    play: Playback | None = None
    pending: int | None = None

    @property
    def mode(self) -> str:
        """``"idle"``, ``"pending"`` (a trigger waits for a clear match) or ``"playing"``."""
        if self.play is not None:
            return "playing"
        return "idle" if self.pending is None else "pending"

    @property
    def first_buffered(self) -> int:
        """The oldest stream frame in the buffer."""
        return self.n - self.frames.shape[0]

    def _slice(self, first: int, last: int) -> slice:
        """Buffer positions of stream frames ``first..last`` (inclusive)."""
        h = self.frames.shape[0]
        a = h - self.n + first
        b = h - self.n + last + 1
        if a < 0 or b > h:
            raise AssertionError(f"frames {first}..{last} are not buffered (n={self.n}, H={h})")
        return slice(a, b)

    def frames_between(self, first: int, last: int) -> np.ndarray:
        """The feature vectors of stream frames ``first..last`` (inclusive)."""
        return self.frames[self._slice(first, last)]

    def window(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """The user's window ``X_i`` (l+k+1, D) and its frames' eq.-1 distances to ``mu``."""
        on = self.params.onset
        sl = self._slice(i - on.look_back, i + on.look_ahead)
        return self.frames[sl], self.base[sl]

    def activity_at(self, i: int) -> float:
        """``s_i``, the activity of stream frame ``i``."""
        return float(self.act[self._slice(i, i)][0])
