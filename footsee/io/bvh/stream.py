"""Writing BVH as it goes: :class:`BvhStreamWriter` appends frames to a file a live session produces.

The text is :func:`~footsee.io.bvh.writer.format_bvh`'s with its default
layout (the root's positions, every joint's ``ZXY`` rotations), written in
pieces: the hierarchy first, then the frame lines of each
:meth:`~BvhStreamWriter.write` (what :func:`~footsee.io.bvh.write_bvh` writes for the same frames, line
for line; only the ``Frames:`` line carries padding).
BVH declares its frame count before the frames, so the ``Frames:`` line is
written with room for ten digits (``Frames: 12`` and spaces; BVH readers
split on white space) and rewritten in place at every :meth:`~BvhStreamWriter.flush`,
after the frame lines: the file on disk is a valid BVH of every frame flushed
so far. A process killed between the two writes of a flush leaves that flush's
frame lines beyond the count (at most ``flush_every`` frames).

The file is written at its path directly, not atomically (it grows for the
whole session; :func:`footsee.io.atomic.atomic_write` is for files written
at once).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import ValidationError
from ...motion import Motion
from .take import DEFAULT_SCALE
from .writer import format_bvh

__all__ = ["BvhStreamWriter"]

_COUNT_WIDTH = 10


def _depth_first(parents) -> list[int]:
    """Joints in the order BVH lists them (depth first, children in index order), as the writer does."""
    children: list[list[int]] = [[] for _ in parents]
    for j in range(1, len(parents)):
        children[parents[j]].append(j)
    out, todo = [], [0]
    while todo:
        j = todo.pop()
        out.append(j)
        todo.extend(reversed(children[j]))
    return out


class BvhStreamWriter:
    """A BVH file for ``skeleton`` at ``rate`` Hz, frames appended as they come.

    ``write(quats, root)`` takes ``(n, J, 4)`` local rotations (xyzw) and
    ``(n, 3)`` root positions (metres); every ``flush_every`` frames (and at
    :meth:`flush` / :meth:`close`) the lines reach the file and the count is
    updated. Channels and precision as :func:`~footsee.io.bvh.write_bvh`'s
    defaults (``ZXY``, 6 decimals, ``scale`` metres per unit). Use as a
    context manager, or call :meth:`close`.

    >>> import tempfile, pathlib
    >>> from footsee.skeleton import common_skeleton
    >>> from footsee.io.bvh import read_bvh
    >>> sk = common_skeleton()
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "live.bvh"
    >>> with BvhStreamWriter(path, sk, 60.0) as w:
    ...     w.write(np.tile([0.0, 0.0, 0.0, 1.0], (3, sk.n_joints, 1)), np.zeros((3, 3)))
    >>> read_bvh(path).n_frames
    3
    """

    def __init__(self, path, skeleton, rate: float, *, flush_every: int = 60, precision: int = 6,
                 scale: float = DEFAULT_SCALE) -> None:
        if not (np.isfinite(rate) and rate > 0):
            raise ValidationError(f"BvhStreamWriter: rate must be positive, got {rate!r}")
        self.path = Path(path)
        self.skeleton = skeleton
        self.rate = float(rate)
        self.flush_every = max(1, int(flush_every))
        self.precision = int(precision)
        self.scale = float(scale)
        self.n_frames = 0
        self._flushed = 0
        self._lines: list[str] = []
        rest = Motion(skeleton, Rotation.from_quat(np.tile([0.0, 0.0, 0.0, 1.0], (1, skeleton.n_joints, 1))),
                      np.zeros((1, 3)), self.rate)
        text = format_bvh(rest, precision=self.precision, scale=self.scale)
        self._hierarchy = text[:text.index("MOTION\n")]
        self._dfs = _depth_first(skeleton.parents)
        self._row = " ".join([f"%.{self.precision}f"] * (3 + 3 * skeleton.n_joints)) + "\n"
        self._fh = open(self.path, "w", encoding="ascii", newline="\n")  # noqa: SIM115 - closed in close()
        self._fh.write(self._hierarchy + "MOTION\n")
        self._count_at = self._fh.tell() + len("Frames: ")
        self._fh.write(f"Frames: {0:<{_COUNT_WIDTH}d}\nFrame Time: {1.0 / self.rate:.10g}\n")
        self._fh.flush()

    def write(self, quats, root) -> None:
        """Append ``n`` frames: ``quats`` ``(n, J, 4)`` xyzw, ``root`` ``(n, 3)`` metres."""
        q = np.asarray(quats, dtype=float)
        r = np.asarray(root, dtype=float)
        J = self.skeleton.n_joints
        if q.ndim != 3 or q.shape[1:] != (J, 4) or r.shape != (q.shape[0], 3):
            raise ValidationError(f"BvhStreamWriter.write: quats must be (n, {J}, 4) and root (n, 3), "
                                  f"got {q.shape} and {r.shape}")
        if not len(q):
            return
        if self._fh.closed:
            raise ValidationError(f"BvhStreamWriter: {self.path} is closed")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(r))):
            raise ValidationError("BvhStreamWriter.write: rotations and root must be finite")
        self._lines.append(self._rows(q, r))
        self.n_frames += len(q)
        if self.n_frames - self._flushed >= self.flush_every:
            self.flush()

    def _rows(self, q: np.ndarray, r: np.ndarray) -> str:
        """The frame lines, as :func:`format_bvh` writes them with its default layout (root positions, then
        each joint's ``ZXY`` Euler angles, joints depth first)."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # gimbal lock: the angles still reproduce the rotation
            ang = Rotation.from_quat(q).as_euler("ZXY", degrees=True)[:, self._dfs]  # (n, J, 3)
        data = np.concatenate([r / self.scale, ang.reshape(len(q), -1)], axis=1)
        data = np.round(data, self.precision) + 0.0  # no "-0.000000"
        return "".join(self._row % tuple(v) for v in data.tolist())

    def flush(self) -> None:
        """Write the pending lines and the frame count; the file is then a valid BVH of every frame so far."""
        if self._fh.closed:
            return
        if self._lines:
            self._fh.write("".join(self._lines))
            self._lines = []
        if self._flushed != self.n_frames:
            self._fh.flush()
            end = self._fh.tell()
            self._fh.seek(self._count_at)
            self._fh.write(f"{self.n_frames:<{_COUNT_WIDTH}d}")
            self._fh.seek(end)
            self._flushed = self.n_frames
        self._fh.flush()

    def close(self) -> Path:
        """Flush and close; returns the path."""
        if not self._fh.closed:
            self.flush()
            self._fh.close()
        return self.path

    def __enter__(self) -> "BvhStreamWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
