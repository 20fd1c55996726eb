"""Run one ``footsee`` command in this process and report the process's peak resident memory.

``python -m footsee.bench.peak OUT.json COMMAND [ARGS...]`` runs
``footsee COMMAND ARGS...`` and writes ``{"exit_code", "peak_mb"}`` to
``OUT.json``: the peak resident set (``VmHWM`` of ``/proc/self/status``, which
starts afresh at ``exec``; ``ru_maxrss`` elsewhere). Used by
:mod:`footsee.bench.memory` in a child process, so the figure is the
command's own.
"""

from __future__ import annotations

import json
import resource
import sys
from pathlib import Path

__all__ = ["peak_mb", "main"]


def peak_mb() -> float:
    """This process's peak resident memory so far, in MB (10^6 bytes)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024 / 1e6
    except OSError:
        pass
    kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return kb * (1 if sys.platform == "darwin" else 1024) / 1e6


def main(argv: list[str] | None = None) -> int:
    from ..cli import main as footsee_main

    argv = sys.argv[1:] if argv is None else argv
    out, rest = Path(argv[0]), argv[1:]
    code = footsee_main(rest)
    out.write_text(json.dumps({"exit_code": int(code), "peak_mb": peak_mb()}))
    return int(code)


if __name__ == "__main__":  # pragma: no cover - run as a child process
    sys.exit(main())
