"""Writing a long BVH in pieces, saved atomically: :class:`BvhSpoolWriter`.

An offline run over a long recording produces the avatar's frames a few at a
time; holding them all (or the whole BVH text) costs memory in proportion to
the recording. This writer formats each batch of frames as it arrives with
:func:`~footsee.io.bvh.writer.format_bvh` (so the file is line for line what
:func:`~footsee.io.bvh.write_bvh` writes for the whole motion), spools the
frame lines to an anonymous temporary file beside the target, and on
:meth:`~BvhSpoolWriter.close` writes hierarchy, frame count and the spooled
lines to the target through :func:`footsee.io.atomic.atomic_write`: the
target holds the old file or the whole new one, never a part. Memory: one
batch of frames.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import ValidationError
from ...motion import Motion
from ..atomic import atomic_write
from .writer import format_bvh

__all__ = ["BvhSpoolWriter"]


class BvhSpoolWriter:
    """A BVH file of ``skeleton`` at ``rate`` Hz, written from batches of frames, replaced at :meth:`close`.

    ``write(quats, root)`` takes ``(n, J, 4)`` local rotations (xyzw) and
    ``(n, 3)`` root positions (metres). Use as a context manager: the file is
    written when the block ends without an exception (an exception discards
    the spool and leaves the target as it was).

    >>> import tempfile, pathlib
    >>> from footsee.skeleton import common_skeleton
    >>> from footsee.io.bvh import read_bvh
    >>> sk = common_skeleton()
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "avatar.bvh"
    >>> with BvhSpoolWriter(path, sk, 60.0) as w:
    ...     w.write(np.tile([0.0, 0.0, 0.0, 1.0], (3, sk.n_joints, 1)), np.zeros((3, 3)))
    >>> read_bvh(path).n_frames
    3
    """

    def __init__(self, path, skeleton, rate: float, *, name: str = "avatar") -> None:
        if not (np.isfinite(rate) and rate > 0):
            raise ValidationError(f"BvhSpoolWriter: rate must be positive, got {rate!r}")
        self.path = Path(path)
        self.skeleton = skeleton
        self.rate = float(rate)
        self.name = name
        self.n_frames = 0
        self._spool = tempfile.TemporaryFile(mode="w+", encoding="ascii", newline="\n",  # noqa: SIM115
                                             dir=self.path.parent, prefix=".bvh-spool-")
        self._header: str | None = None

    def write(self, quats, root) -> None:
        """Append ``n`` frames: ``quats`` ``(n, J, 4)`` xyzw, ``root`` ``(n, 3)`` metres."""
        q = np.asarray(quats, dtype=float)
        r = np.asarray(root, dtype=float)
        J = self.skeleton.n_joints
        if q.ndim != 3 or q.shape[1:] != (J, 4) or r.shape != (q.shape[0], 3):
            raise ValidationError(f"BvhSpoolWriter.write: quats must be (n, {J}, 4) and root (n, 3), "
                                  f"got {q.shape} and {r.shape}")
        if not len(q):
            return
        if self._spool.closed:
            raise ValidationError(f"BvhSpoolWriter: {self.path} is already written")
        text = format_bvh(Motion(self.skeleton, Rotation.from_quat(q), r, self.rate, name=self.name))
        head, _, rest = text.partition("MOTION\n")
        rest = rest.split("\n", 2)[2]  # past "Frames:" and "Frame Time:"
        if self._header is None:
            self._header = head
        self._spool.write(rest)
        self.n_frames += len(q)

    def close(self) -> Path:
        """Write the target atomically (hierarchy, frame count, every frame) and drop the spool."""
        if self._spool.closed:
            return self.path
        if self._header is None:
            self._spool.close()
            raise ValidationError(f"BvhSpoolWriter: no frames were written for {self.path}")
        try:
            self._spool.flush()
            self._spool.seek(0)
            with atomic_write(self.path) as fh:
                fh.write(f"{self._header}MOTION\nFrames: {self.n_frames}\nFrame Time: {1.0 / self.rate:.10g}\n"
                         .encode("ascii"))
                shutil.copyfileobj(_Encoded(self._spool), fh, 1 << 20)
        finally:
            self._spool.close()
        return self.path

    def discard(self) -> None:
        """Drop the spooled frames; the target is not touched."""
        self._spool.close()

    def __enter__(self) -> "BvhSpoolWriter":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.discard()


class _Encoded:
    """A text file read as ASCII bytes, for :func:`shutil.copyfileobj` into a binary file."""

    def __init__(self, fh) -> None:
        self._fh = fh

    def read(self, n: int = -1) -> bytes:
        return self._fh.read(n).encode("ascii")
