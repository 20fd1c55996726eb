"""Kill-safe file writes: every file the project writes goes through :func:`atomic_write`.

A write goes to a temporary file in the target's folder (the same file
system, so the final ``os.replace`` is atomic), named
``.<target name>.<pid>-<random>.footsee-partial`` so that anyone listing the
folder can tell what it is and whose it was. On success the data are flushed
and ``fsync``-ed, the file is renamed over the target and the folder entry is
``fsync``-ed; on any exception the temporary file is removed and the
exception re-raised, leaving the target as it was (absent, or the old bytes).

A process killed mid-write (SIGKILL, power loss) cannot clean up after itself;
its temporary file is *stale*, and the next write to the same target removes
it: a temporary file is stale when the process named in it no longer runs, or
when it is older than :data:`STALE_AFTER` seconds (a process on another
machine sharing the folder, a reused process id).

Examples
--------
>>> import tempfile, pathlib
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> with atomic_write(folder / "x.txt") as fh:
...     _ = fh.write(b"hello")
>>> (folder / "x.txt").read_bytes(), sorted(p.name for p in folder.iterdir())
(b'hello', ['x.txt'])
"""

from __future__ import annotations

import contextlib
import os
import secrets
import time
from pathlib import Path
from typing import Iterator

__all__ = ["TEMP_SUFFIX", "STALE_AFTER", "atomic_write", "write_bytes", "write_text", "temp_files", "sweep_stale"]

#: The suffix every temporary file of an unfinished write carries.
TEMP_SUFFIX = ".footsee-partial"
#: Age in seconds after which a temporary file counts as stale whatever its process.
STALE_AFTER = 3600.0


def _prefix(target: Path) -> str:
    return f".{target.name}."


def temp_files(target) -> list[Path]:
    """The temporary files of unfinished writes to ``target`` present in its folder."""
    target = Path(target)
    prefix = _prefix(target)
    try:
        entries = list(os.scandir(target.parent))
    except OSError:
        return []
    return sorted(Path(e.path) for e in entries if e.name.startswith(prefix) and e.name.endswith(TEMP_SUFFIX))


def _pid_of(temp: Path, target: Path) -> int | None:
    middle = temp.name[len(_prefix(target)):-len(TEMP_SUFFIX)]
    pid, _, _ = middle.partition("-")
    return int(pid) if pid.isdigit() else None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    except (OSError, OverflowError):
        return False
    return True


def _is_stale(temp: Path, target: Path, now: float) -> bool:
    try:
        age = now - temp.stat().st_mtime
    except OSError:
        return False
    if age > STALE_AFTER:
        return True
    pid = _pid_of(temp, target)
    return pid is None or (pid != os.getpid() and not _alive(pid))


def sweep_stale(target) -> list[Path]:
    """Remove the stale temporary files of earlier writes to ``target``; returns those removed."""
    target = Path(target)
    now = time.time()
    removed = []
    for temp in temp_files(target):
        if _is_stale(temp, target, now):
            with contextlib.suppress(FileNotFoundError):
                temp.unlink()
                removed.append(temp)
    return removed


def _fsync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # some systems cannot open folders; the rename is still atomic
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_write(path) -> Iterator:
    """Open a binary file that replaces ``path`` only when the block completes.

    Stale temporary files of earlier writes to ``path`` are removed first
    (:func:`sweep_stale`). The new file gets the usual permissions (``0666``
    less the umask), not a temporary file's ``0600``.
    """
    path = Path(path)
    sweep_stale(path)
    temp = path.parent / f"{_prefix(path)}{os.getpid()}-{secrets.token_hex(4)}{TEMP_SUFFIX}"
    fd = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(temp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temp)
        raise
    _fsync_folder(path.parent)


def write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (:func:`atomic_write`)."""
    path = Path(path)
    with atomic_write(path) as fh:
        fh.write(data)
    return path


def write_text(path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (:func:`atomic_write`)."""
    return write_bytes(path, text.encode(encoding))
