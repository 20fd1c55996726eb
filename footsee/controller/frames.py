"""The controller's 60 Hz output as arrays: a :class:`FrameBlock` of frames, an :class:`OutputFrame` view of one."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain

import numpy as np

__all__ = ["OutputFrame", "FrameBlock"]


@dataclass(frozen=True, eq=False)
class OutputFrame:
    """One 60 Hz avatar frame (a view of one row of a :class:`FrameBlock`).

    Attributes
    ----------
    index
        Output frame index at 60 Hz: ``5 * pad_frame + j``, ``j = 0..4``
        (negative for pre-roll frames).
    pad_frame
        The pad frame whose interval this frame shows.
    emit_time
        When the controller hands it out: ``(pad_frame + k + 2) / pad rate`` s,
        the arrival of pad frame ``pad_frame + k + 1``.
    display_time
        When a 60 Hz display shows it: ``emit_time + j / 60``.
    quats
        ``(J, 4)`` local joint rotations, xyzw.
    root
        ``(3,)`` root position, metres.
    source
        The database take name (an action), the rule motion's name, ``"idle"``
        or ``"hold"``.
    take, take_frame
        The motion sampled (database take, rule motion, or the idle loop's
        take) and the fractional motion frame in it (None for ``"hold"``).
    mode
        One of :data:`~footsee.controller.MODES`.
    label
        The class key shown (``quiet/-/-`` while idle or holding).
    transition
        Weight of the decaying transition displacement (0 outside transitions).
    """

    index: int
    pad_frame: int
    emit_time: float
    display_time: float
    quats: np.ndarray
    root: np.ndarray
    source: str
    take: str | None
    take_frame: float | None
    mode: str
    label: str
    transition: float = 0.0


_ARRAYS = ("index", "pad_frame", "emit_time", "display_time", "quats", "root", "take_frame", "transition")
_NAMES = ("source", "take", "mode", "label")


@dataclass(frozen=True, eq=False)
class FrameBlock:
    """Consecutive output frames as arrays (``n`` frames of ``J`` joints); read-only.

    Columns as in :class:`OutputFrame`: ``index``, ``pad_frame`` ``(n,)`` int;
    ``emit_time``, ``display_time``, ``transition`` ``(n,)``; ``quats``
    ``(n, J, 4)``; ``root`` ``(n, 3)``; ``take_frame`` ``(n,)`` (NaN for
    ``"hold"`` frames); ``source``, ``take``, ``mode``, ``label``: tuples of
    ``n`` strings (``take`` None for ``"hold"``). Iterating gives
    :class:`OutputFrame` views; ``block[i]`` one frame, ``block[a:b]`` or
    ``block[mask]`` a block.
    """

    index: np.ndarray
    pad_frame: np.ndarray
    emit_time: np.ndarray
    display_time: np.ndarray
    quats: np.ndarray
    root: np.ndarray
    take_frame: np.ndarray
    transition: np.ndarray
    source: tuple
    take: tuple
    mode: tuple
    label: tuple

    def __len__(self) -> int:
        return int(self.index.shape[0])

    def frame(self, n: int) -> OutputFrame:
        tf = float(self.take_frame[n])
        return OutputFrame(int(self.index[n]), int(self.pad_frame[n]), float(self.emit_time[n]),
                           float(self.display_time[n]), self.quats[n], self.root[n], self.source[n], self.take[n],
                           None if np.isnan(tf) else tf, self.mode[n], self.label[n], float(self.transition[n]))

    def __iter__(self):
        return (self.frame(n) for n in range(len(self)))

    def __getitem__(self, item):
        if isinstance(item, (int, np.integer)):
            n = int(item)
            if not -len(self) <= n < len(self):
                raise IndexError(f"frame {n} of a block of {len(self)}")
            return self.frame(n % len(self))
        idx = np.arange(len(self))[item]
        cols = {c: getattr(self, c)[idx] for c in _ARRAYS}
        names = {c: tuple(getattr(self, c)[i] for i in idx) for c in _NAMES}
        return FrameBlock(**cols, **names)

    def freeze(self) -> "FrameBlock":
        for c in _ARRAYS:
            getattr(self, c).setflags(write=False)
        return self

    @staticmethod
    def empty(n_joints: int) -> "FrameBlock":
        z = np.zeros(0)
        return FrameBlock(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), z, z, np.zeros((0, n_joints, 4)),
                          np.zeros((0, 3)), z, z, (), (), (), ())

    @staticmethod
    def concat(blocks, n_joints: int) -> "FrameBlock":
        """The blocks one after another (an empty block for none)."""
        blocks = [b for b in blocks if len(b)]
        if not blocks:
            return FrameBlock.empty(n_joints)
        if len(blocks) == 1:
            return blocks[0]
        cols = {c: np.concatenate([getattr(b, c) for b in blocks]) for c in _ARRAYS}
        names = {c: tuple(chain.from_iterable(getattr(b, c) for b in blocks)) for c in _NAMES}
        return FrameBlock(**cols, **names).freeze()
