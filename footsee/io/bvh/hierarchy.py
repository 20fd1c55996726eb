"""The ``HIERARCHY`` section of a BVH file: joints, offsets, channels and End Sites, with line numbers.

The parser is iterative (a stack of open joints), so nesting depth costs no
recursion; every error names the line. Offsets are kept in file units here;
:mod:`footsee.io.bvh.reader` converts them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import FormatError
from .. import limits as L
from .take import CHANNELS

__all__ = ["Hierarchy", "Tokens", "parse_hierarchy", "quote"]

_KEYWORDS = {"ROOT", "JOINT", "End", "OFFSET", "CHANNELS", "{", "}", "MOTION", "HIERARCHY"}
#: Largest OFFSET coordinate in file units (1e6: 10 km in centimetres); the reader checks metres again.
MAX_FILE_OFFSET = 1e6


def quote(token: str) -> str:
    """A token quoted for a message, cut to a readable length."""
    return repr(token) if len(token) <= 40 else repr(token[:40]) + "..."


class Tokens:
    """The hierarchy's tokens with their 1-based line numbers (up to the ``MOTION`` line)."""

    def __init__(self, lines: list[str], path, last_line: int):
        self.path = path
        self.toks: list[str] = []
        self.nums: list[int] = []
        for i, line in enumerate(lines, start=1):
            parts = line.split()
            self.toks.extend(parts)
            self.nums.extend([i] * len(parts))
            if parts and parts[0] == "MOTION":
                break
        self.last_line = max(last_line, 1)
        self.i = 0

    def error(self, message: str, line: int | None = None) -> FormatError:
        return FormatError(self.path, self.line if line is None else line, message)

    def peek(self) -> str | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    @property
    def line(self) -> int:
        return self.nums[self.i] if self.i < len(self.toks) else self.last_line

    def next(self, what: str) -> str:
        if self.i >= len(self.toks):
            raise self.error(f"file ends where {what} was expected")
        t = self.toks[self.i]
        self.i += 1
        return t

    def expect(self, tok: str, context: str) -> None:
        line = self.line
        t = self.next(f"{tok!r} {context}")
        if t != tok:
            raise self.error(f"expected {tok!r} {context}, found {quote(t)}", line)

    def rest_of_line(self) -> list[str]:
        """The remaining tokens on the current token's line (for names holding spaces)."""
        if self.i >= len(self.toks):
            return []
        ln = self.nums[self.i - 1] if self.i > 0 else self.nums[0]
        out = []
        while self.i < len(self.toks) and self.nums[self.i] == ln:
            out.append(self.toks[self.i])
            self.i += 1
        if out and out[-1] == "{" and len(out) > 1:  # "JOINT name {" on one line
            out.pop()
            self.i -= 1
        return out


@dataclass
class Hierarchy:
    """Joints in file order: names, parents, offsets (file units), channels; End Sites as (joint, offset)."""

    names: list[str] = field(default_factory=list)
    parents: list[int] = field(default_factory=list)
    offsets: list[tuple[float, float, float]] = field(default_factory=list)
    channels: list[tuple[str, ...]] = field(default_factory=list)
    ends: list[tuple[int, tuple[float, float, float]]] = field(default_factory=list)


def _offset(tk: Tokens, owner: str) -> tuple[float, float, float]:
    line = tk.line
    tk.expect("OFFSET", f"in {owner}")
    vals = tk.rest_of_line()
    if len(vals) != 3:
        raise tk.error(f"OFFSET of {owner} needs 3 values on its line, found {len(vals)}", line)
    out = []
    for v in vals:
        try:
            x = float(v)
        except ValueError:
            raise tk.error(f"OFFSET of {owner}: {v[:40]!r} is not a number", line) from None
        if not (np.isfinite(x) and abs(x) <= MAX_FILE_OFFSET):
            raise tk.error(f"OFFSET of {owner}: {v[:40]!r} is not a finite number within +-{MAX_FILE_OFFSET:g}", line)
        out.append(x)
    return tuple(out)


def _channels(tk: Tokens, name: str) -> tuple[str, ...]:
    ch_line = tk.line
    if tk.peek() != "CHANNELS":
        raise tk.error(f"bad CHANNELS declaration: joint {name} has no CHANNELS line", ch_line)
    tk.next("CHANNELS")
    n_tok = tk.next(f"the channel count of joint {name}")
    try:
        n = int(n_tok)
    except ValueError:
        raise tk.error(f"bad CHANNELS declaration of joint {name}: count {quote(n_tok)} is not an integer",
                       ch_line) from None
    if not 0 <= n <= 6:
        raise tk.error(f"bad CHANNELS declaration of joint {name}: {n} channels (0 to 6 allowed)", ch_line)
    chs: list[str] = []
    for k in range(n):
        c = tk.peek()
        canon = CHANNELS.get(c.lower()) if c is not None else None
        if canon is None:
            found = "the end of the file" if c is None else quote(c)
            raise tk.error(f"bad CHANNELS declaration of joint {name}: declares {n} channels, "
                           f"channel {k + 1} is {found} (expected Xposition ... Zrotation)", ch_line)
        if canon in chs:
            raise tk.error(f"bad CHANNELS declaration of joint {name}: {canon} listed twice", ch_line)
        tk.next("a channel")
        chs.append(canon)
    if tk.peek() is not None and tk.peek().lower() in CHANNELS:
        raise tk.error(f"bad CHANNELS declaration of joint {name}: declares {n} channels but lists more", ch_line)
    return tuple(chs)


def _joint(tk: Tokens, h: Hierarchy, stack: list, kw: str, line: int) -> None:
    """``ROOT name`` / ``JOINT name`` (already read as ``kw``): name, ``{``, OFFSET, CHANNELS; opens it."""
    if kw == "ROOT" and h.names:
        raise tk.error("a second ROOT: only one skeleton per file is supported", line)
    if kw == "JOINT" and not stack:
        raise tk.error("JOINT outside the ROOT's braces", line)
    if len(h.names) >= L.MAX_JOINTS:
        raise tk.error(f"more than {L.MAX_JOINTS} joints", line)
    name_toks = tk.rest_of_line()
    if not name_toks or name_toks[0] in _KEYWORDS:
        raise tk.error(f"{kw} without a name", line)
    name = " ".join(name_toks)
    if name in h.names:
        raise tk.error(f"duplicate joint name {quote(name)}", line)
    tk.expect("{", f"after {kw} {name}")
    h.offsets.append(_offset(tk, f"joint {name}"))
    h.channels.append(_channels(tk, name))
    h.names.append(name)
    h.parents.append(stack[-1][0] if stack else -1)
    stack.append((len(h.names) - 1, name, line))


def _end_site(tk: Tokens, h: Hierarchy, stack: list, line: int) -> None:
    if not stack:
        raise tk.error("End Site outside the ROOT's braces", line)
    owner = stack[-1][1]
    site_tok = tk.next("'Site' after 'End'")
    if site_tok != "Site":
        raise tk.error(f"expected 'End Site', found 'End' {quote(site_tok)}", line)
    tk.expect("{", f"after End Site of joint {owner}")
    off = _offset(tk, f"End Site of joint {owner}")
    tk.expect("}", f"closing the End Site of joint {owner}")
    if len(h.ends) >= 10 * L.MAX_JOINTS:
        raise tk.error(f"more than {10 * L.MAX_JOINTS} End Sites", line)
    h.ends.append((stack[-1][0], off))


def _start(tk: Tokens) -> None:
    t = tk.peek()
    if t != "HIERARCHY":
        raise tk.error("missing HIERARCHY: a BVH file starts with the keyword HIERARCHY"
                       + ("" if t is None else f", found {quote(t)}"))
    tk.next("HIERARCHY")
    if tk.peek() != "ROOT":
        raise tk.error("expected ROOT after HIERARCHY" + ("" if tk.peek() is None else f", found {quote(tk.peek())}"))


def parse_hierarchy(tk: Tokens) -> Hierarchy:
    """Read ``HIERARCHY`` ... ``MOTION`` from ``tk``; a :class:`FormatError` names the first bad line."""
    _start(tk)
    h = Hierarchy()
    stack: list[tuple[int, str, int]] = []  # open joints: (index, name, line opened)
    while True:
        line = tk.line
        kw = tk.next("a joint, an End Site or '}'")
        if kw in ("ROOT", "JOINT"):
            _joint(tk, h, stack, kw, line)
        elif kw == "End":
            _end_site(tk, h, stack, line)
        elif kw == "}":
            if not stack:
                raise tk.error("unmatched '}'", line)
            stack.pop()
            if not stack:
                break
        elif kw == "MOTION":
            j_name, j_line = stack[-1][1], stack[-1][2]
            raise tk.error(f"a missing '}}': joint {j_name} opened on line {j_line} is not closed", line)
        else:
            raise tk.error(f"unexpected {quote(kw)} inside joint {stack[-1][1]} (expected JOINT, End Site or '}}')",
                           line)
    t = tk.peek()
    if t != "MOTION":
        raise tk.error("missing MOTION section after the hierarchy" + ("" if t is None else f", found {quote(t)}"))
    tk.next("MOTION")
    if tk.peek() is not None:
        raise tk.error(f"unexpected {quote(tk.peek())} after MOTION")
    return h
