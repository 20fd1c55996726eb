"""The command line: ``footsee COMMAND [options]``.

One module per command in this package, each with ``NAME``, ``HELP``,
``DESCRIPTION``, ``add_arguments(parser)`` and ``run(args) -> int``; adding a
command is one module plus one line of :data:`COMMANDS`. This module builds the
parser from that registry and is the one error path: whatever goes wrong
(bad options, a missing or malformed input, an output that cannot be written,
a reader's :class:`~footsee.errors.FormatError`) is printed as one line
``footsee CMD: what is wrong`` on stderr with exit code 2; no traceback
reaches the user (an unexpected internal error prints its type and message,
exit code 1; ``FOOTSEE_TRACEBACK=1`` shows the traceback instead).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

__all__ = ["COMMANDS", "build_parser", "main"]

#: The commands, in the order ``footsee --help`` lists them (module names in this package).
COMMANDS = ("data", "build_db", "evaluate", "recognize", "serve_pad", "live", "demo",
            "bench",
            "sweep")

_DESCRIPTION = ("FootSee workbench: a foot-pressure pad drives a full-body avatar "
                "(Yin and Pai, SCA 2003), re-implemented for research.")


class _Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line, ``footsee CMD: what is wrong``, exit code 2."""

    def error(self, message: str):  # noqa: D102 - argparse's hook
        hint = f" (see {self.prog} --help)"
        self.exit(2, f"{self.prog}: {_one_line(message)}{hint}\n")


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def build_parser() -> argparse.ArgumentParser:
    """The ``footsee`` parser with one sub-command per module of :data:`COMMANDS`."""
    parser = _Parser(prog="footsee", description=_DESCRIPTION,
                     epilog="Run 'footsee COMMAND --help' for the options of a command.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    for module_name in COMMANDS:
        mod = importlib.import_module(f"{__name__}.{module_name}")
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.DESCRIPTION,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        mod.add_arguments(p)
        p.set_defaults(func=mod.run)
    return parser


def _report(command: str | None, message: str) -> None:
    prefix = "footsee" if not command else f"footsee {command}"
    print(f"{prefix}: {_one_line(message)}", file=sys.stderr)


def _os_message(exc: OSError) -> str:
    where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
    return f"cannot access{where}: {exc.strerror or exc}"


def main(argv: list[str] | None = None) -> int:
    """Run ``footsee`` with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    from ..errors import FootSeeError

    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error already printed (2)
        return int(exc.code or 0)
    command = args.command
    try:
        return int(args.func(args) or 0)
    except FootSeeError as exc:
        _report(command, str(exc))
    except OSError as exc:
        _report(command, _os_message(exc))
    except MemoryError:
        _report(command, "out of memory")
    except KeyboardInterrupt:
        _report(command, "interrupted")
        return 130
    except Exception as exc:  # noqa: BLE001 - the last line of defence: no traceback for the user
        if os.environ.get("FOOTSEE_TRACEBACK"):
            raise
        _report(command, f"internal error: {type(exc).__name__}: {exc} "
                         "(set FOOTSEE_TRACEBACK=1 to see where; please report it)")
        return 1
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
