"""The fuzz harness behind tests/test_fuzz.py: seeds, structured mutations, a time bound and the oracle.

Every reader is fed mutated copies of real files (the shared BVH, ASF, AMC,
Tekscan and MUN104 files, cut to a few frames so an input parses in
milliseconds) and of files the project writes (pad recordings, databases).
Mutations are structured -- tokens replaced by NaN, infinities, huge or
negative numbers, lines dropped, duplicated or swapped, JSON header fields
given other types, arrays given other dtypes, shapes or values, zip members
dropped, declared sizes inflated -- and byte-level (flips, cuts, inserts).

The oracle sorts every outcome:

* ``accepted``: the reader returned an object and it holds no garbage (the
  reader's own ``garbage`` check below: non-finite values, non-unit
  quaternions, values outside the stated limits of footsee.io.limits);
* ``refused``: a FootSeeError (FormatError, ValidationError) -- the reader
  said what is wrong;
* ``non-domain``: any other exception (a bug: its type and message are kept);
* ``garbage``: accepted, but the object fails the garbage check;
* ``hang``: the reader took longer than the per-input bound (SIGALRM).

The goal: no non-domain exception, no garbage, no hang.
"""

from __future__ import annotations

import io
import json
import math
import os
import signal
import warnings
import zipfile
from collections import Counter
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from footsee.errors import FootSeeError
from footsee.io import limits as L

#: Seconds one input may take before it counts as a hang.
TIME_BOUND = float(os.environ.get("FOOTSEE_FUZZ_TIME_BOUND", "5"))
#: Examples per reader: a few in ``make test``, ``FOOTSEE_FUZZ_EXAMPLES`` (10,000 in ``make fuzz``) otherwise.
EXAMPLES = int(os.environ.get("FOOTSEE_FUZZ_EXAMPLES", "40"))

NASTY_NUMBERS = ["nan", "NaN", "inf", "-inf", "Infinity", "1e308", "-1e308", "1e-300", "0", "-0", "-1", "-1e9",
                 "999999999", "2147483648", "9" * 40, "1e400", "0x10", "1_000", "", "1.5", "-7.25"]
NASTY_TOKENS = ["{", "}", "B", "@@", "ROOT", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "MOTION", "Frame",
                "Frames:", "begin", "end", ":hierarchy", ":bonedata", "root", "dof", "rx", "ASCII_DATA", ",", "#",
                "\x00", "\xff", "é", "\t", "Xrotation", "Yposition", "ROWS", "COLS", "UNITS", "true", "null"]


class Hang(Exception):
    """The input took longer than :data:`TIME_BOUND`."""


@contextmanager
def time_bound(seconds: float = TIME_BOUND):
    """Raise :class:`Hang` in the block after ``seconds`` (SIGALRM; main thread only)."""
    def on_alarm(signum, frame):
        raise Hang(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


@dataclass
class Stats:
    """Outcome counts of one reader's fuzz run, with the first examples of each bad outcome."""

    reader: str
    counts: Counter = field(default_factory=Counter)
    examples: dict = field(default_factory=dict)

    def run(self, read, payload: bytes, path: Path, garbage) -> None:
        path.write_bytes(payload)
        try:
            with time_bound():
                obj = read(path)
            problem = garbage(obj)
        except Hang as exc:
            return self._bad("hang", exc, payload)
        except FootSeeError as exc:
            self.counts["refused"] += 1
            if "\n" in str(exc):
                self._bad("multi-line message", exc, payload)
            return None
        except Exception as exc:  # noqa: BLE001 - the point: any other exception is a finding
            return self._bad("non-domain", exc, payload)
        if problem:
            return self._bad("garbage", problem, payload)
        self.counts["accepted"] += 1
        return None

    def _bad(self, kind: str, what, payload: bytes) -> None:
        self.counts[kind] += 1
        sig = f"{type(what).__name__}: {str(what)[:160]}" if isinstance(what, BaseException) else str(what)[:160]
        self.examples.setdefault(kind, {}).setdefault(sig, payload[:2000])

    @property
    def n(self) -> int:
        return sum(v for k, v in self.counts.items() if k != "multi-line message")

    @property
    def bad(self) -> int:
        return sum(self.counts[k] for k in ("non-domain", "garbage", "hang", "multi-line message"))

    def summary(self) -> str:
        head = f"{self.reader}: {self.n} inputs, " + ", ".join(f"{k} {v}" for k, v in sorted(self.counts.items()))
        lines = [head]
        for kind, sigs in self.examples.items():
            for sig in list(sigs)[:5]:
                lines.append(f"  {kind}: {sig}")
        return "\n".join(lines)

    def record(self) -> None:
        """Append the counts to ``$FOOTSEE_FUZZ_REPORT`` (JSON lines) when it is set."""
        dest = os.environ.get("FOOTSEE_FUZZ_REPORT")
        if dest:
            with open(dest, "a") as fh:
                fh.write(json.dumps({"reader": self.reader, "inputs": self.n, **self.counts,
                                     "signatures": {k: list(v)[:10] for k, v in self.examples.items()}}) + "\n")


# -- mutations of text ------------------------------------------------------------------


def _token_spans(text: str) -> list[tuple[int, int]]:
    spans, i, n = [], 0, len(text)
    while i < n:
        while i < n and text[i] in " \t\r\n,":
            i += 1
        j = i
        while j < n and text[j] not in " \t\r\n,":
            j += 1
        if j > i:
            spans.append((i, j))
        i = j
    return spans


def mutate_text(draw, text: str) -> str:
    """One to three structured mutations of ``text`` (tokens, lines), ``draw(strategy)`` deciding."""
    from hypothesis import strategies as st

    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["number", "token", "drop-token", "dup-line", "drop-line", "swap-lines",
                                   "cut", "insert-line", "repeat-token"]))
        spans = _token_spans(text)
        lines = text.split("\n")
        if op in ("number", "token", "drop-token", "repeat-token") and spans:
            a, b = spans[draw(st.integers(0, len(spans) - 1))]
            if op == "number":
                new = draw(st.sampled_from(NASTY_NUMBERS))
            elif op == "token":
                new = draw(st.sampled_from(NASTY_TOKENS + [text[x:y] for x, y in spans[:50]]))
            elif op == "repeat-token":
                new = " ".join([text[a:b]] * draw(st.integers(2, 50)))
            else:
                new = ""
            text = text[:a] + new + text[b:]
        elif op == "dup-line" and lines:
            k = draw(st.integers(0, len(lines) - 1))
            text = "\n".join(lines[:k + 1] + [lines[k]] * draw(st.integers(1, 3)) + lines[k + 1:])
        elif op == "drop-line" and lines:
            k = draw(st.integers(0, len(lines) - 1))
            text = "\n".join(lines[:k] + lines[k + 1:])
        elif op == "swap-lines" and len(lines) > 1:
            i, j = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif op == "cut":
            text = text[:draw(st.integers(0, len(text)))]
        elif op == "insert-line":
            k = draw(st.integers(0, len(lines)))
            new = " ".join(draw(st.lists(st.sampled_from(NASTY_NUMBERS + NASTY_TOKENS), min_size=1, max_size=6)))
            text = "\n".join(lines[:k] + [new] + lines[k:])
    return text


def mutate_bytes(draw, data: bytes, n_max: int = 3) -> bytes:
    """Byte-level damage: flips, cuts, inserts and zero runs."""
    from hypothesis import strategies as st

    b = bytearray(data)
    for _ in range(draw(st.integers(1, n_max))):
        op = draw(st.sampled_from(["flip", "cut", "insert", "zero"]))
        k = draw(st.integers(0, max(len(b) - 1, 0)))
        if op == "flip" and b:
            b[k] ^= draw(st.integers(1, 255))
        elif op == "cut":
            del b[k:]
        elif op == "insert":
            b[k:k] = draw(st.binary(min_size=1, max_size=16))
        elif op == "zero" and b:
            b[k:k + draw(st.integers(1, 64))] = bytes(min(64, len(b) - k))
    return bytes(b)


def text_input(draw, seeds: list[bytes]) -> bytes:
    """A seed mutated as text (mostly) or as bytes."""
    from hypothesis import strategies as st

    seed = draw(st.sampled_from(seeds))
    how = draw(st.sampled_from(["text", "text", "text", "bytes", "both"]))
    if how == "bytes":
        return mutate_bytes(draw, seed)
    out = mutate_text(draw, seed.decode("latin-1")).encode("latin-1", "replace")
    return mutate_bytes(draw, out, 2) if how == "both" else out


# -- mutations of NPZ archives --------------------------------------------------------------


def read_members(data: bytes) -> dict[str, np.ndarray]:
    """The arrays of a trusted seed archive."""
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


_VALUES = [np.nan, np.inf, -np.inf, -1.0, 0.0, 1e308, -1e308, 1e-300, 2.0, 256.0, 1e9]
_DTYPES = [np.int16, np.float32, np.uint8, np.bool_, np.int64, np.complex64, "U5", np.uint16]


def mutate_array(draw, a: np.ndarray) -> np.ndarray:
    """Another value, dtype or shape for one array."""
    from hypothesis import strategies as st

    op = draw(st.sampled_from(["value", "value", "dtype", "shape", "scalar", "empty", "scale"]))
    a = np.array(a)
    if op == "value" and a.size and a.dtype.kind in "fiub":
        flat = a.astype(float).reshape(-1) if a.dtype.kind != "f" else a.reshape(-1).copy()
        flat[draw(st.integers(0, flat.size - 1))] = draw(st.sampled_from(_VALUES))
        with np.errstate(all="ignore"):
            return flat.reshape(a.shape).astype(a.dtype) if draw(st.booleans()) and a.dtype.kind == "f" else \
                flat.reshape(a.shape)
    if op == "dtype":
        with np.errstate(all="ignore"):
            try:
                return a.astype(draw(st.sampled_from(_DTYPES)))
            except (ValueError, TypeError):
                return a
    if op == "shape" and a.ndim:
        choice = draw(st.sampled_from(["drop", "add", "flat", "transpose"]))
        if choice == "drop":
            return a[:-1]
        if choice == "add":
            return np.concatenate([a, a[-1:]]) if a.shape[0] else a
        return a.reshape(-1) if choice == "flat" else a.T
    if op == "scalar":
        return np.array(draw(st.sampled_from(_VALUES + ["x", "footsee-pad", "footsee-database"])))
    if op == "empty" and a.ndim:
        return a[:0]
    if op == "scale" and a.dtype.kind == "f":
        return a * draw(st.sampled_from([0.0, -1.0, 2.0, 1e6, 1e-6]))
    return a


def mutate_json(draw, value, depth: int = 0):
    """A JSON value with one node replaced, dropped, retyped or nested deeply."""
    from hypothesis import strategies as st

    if isinstance(value, (dict, list)) and value and depth < 12 and draw(st.integers(0, 3)):
        keys = list(value) if isinstance(value, dict) else list(range(len(value)))
        k = draw(st.sampled_from(keys))
        out = dict(value) if isinstance(value, dict) else list(value)
        op = draw(st.sampled_from(["recurse", "recurse", "recurse", "drop", "extra"]))
        if op == "drop":
            del out[k]
        elif op == "extra":
            if isinstance(out, dict):
                out["extra"] = 1
            else:
                out.append(out[k])
        else:
            out[k] = mutate_json(draw, value[k], depth + 1)
        return out
    return draw(st.sampled_from([None, True, False, 0, -1, 1.5, 1e308, -1e308, float("nan"), float("inf"), "",
                                 "x", "kick/left/high", [], {}, [1, 2, 3], {"a": 1}, 10**30, [[[[[[0]]]]]],
                                 "[" * 1000, 2**31, 1e-300]))


def write_members(draw, arrays: dict[str, np.ndarray]) -> bytes:
    """Serialize (sometimes with ``np.savez``, sometimes our writer), maybe with an inflated array header."""
    from hypothesis import strategies as st

    from footsee.io.npz import write_archive

    buf = io.BytesIO()
    how = draw(st.sampled_from(["ours", "ours", "ours", "savez", "savez", "bomb"]))
    if how == "savez":
        np.savez(buf, **arrays)
    elif how == "ours" or not arrays:
        write_archive(buf, arrays)
    else:  # one member whose .npy header declares a huge shape over a little data
        name = draw(st.sampled_from(sorted(arrays)))
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            for k, a in arrays.items():
                with zf.open(k + ".npy", "w", force_zip64=True) as fh:
                    if k == name:
                        shape = (2**31,) + tuple(np.shape(a)[1:])
                        np.lib.format.write_array_header_2_0(fh, {"descr": np.lib.format.dtype_to_descr(
                            np.asarray(a).dtype), "fortran_order": False, "shape": shape})
                        fh.write(np.ascontiguousarray(a).tobytes())
                    else:
                        np.lib.format.write_array(fh, np.asarray(a), allow_pickle=False)
    return buf.getvalue()


def _json_or_none(a):
    try:
        return json.loads(bytes(np.asarray(a, dtype=np.uint8)).decode())
    except (TypeError, ValueError):
        return None


def npz_input(draw, seeds: list[bytes], header: str | None = None) -> bytes:
    """A seed archive mutated structurally (arrays, members, the JSON ``header``) and/or as bytes."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # casts of NaN, complex values: the point of the mutations
        return _npz_input(draw, seeds, header)


def _npz_input(draw, seeds: list[bytes], header: str | None) -> bytes:
    from hypothesis import strategies as st

    seed = draw(st.sampled_from(seeds))
    if draw(st.integers(0, 4)) == 0:
        return mutate_bytes(draw, seed)
    arrays = read_members(seed)
    for _ in range(draw(st.integers(1, 2))):
        op = draw(st.sampled_from(["array", "array", "header", "header", "drop", "add", "rename"]))
        name = draw(st.sampled_from(sorted(arrays))) if arrays else None
        doc = _json_or_none(arrays.get(header)) if header else None
        if op == "header" and doc is not None:
            text = json.dumps(mutate_json(draw, doc))
            if draw(st.integers(0, 5)) == 0:
                text = mutate_text(draw, text)
            arrays[header] = np.frombuffer(text.encode("utf-8", "replace"), dtype=np.uint8)
        elif op == "array" and name:
            arrays[name] = mutate_array(draw, arrays[name])
        elif op == "drop" and name:
            del arrays[name]
        elif op == "add":
            arrays[draw(st.sampled_from(["junk", "t9_quats", "header", "frames"]))] = np.zeros(3)
        elif op == "rename" and name:
            arrays[name + "_x"] = arrays.pop(name)
    data = write_members(draw, arrays)
    return mutate_bytes(draw, data, 1) if draw(st.integers(0, 5)) == 0 else data


# -- garbage checks -------------------------------------------------------------------------


def _finite_within(a, bound: float) -> bool:
    a = np.asarray(a, dtype=float)
    return bool(np.all(np.isfinite(a)) and np.all(np.abs(a) <= bound * (1 + 1e-9)))


def motion_garbage(m) -> str | None:
    """Garbage in a Motion: non-finite or non-unit rotations, implausible root, offsets, sites or rate."""
    q = m.rotations.as_quat()
    if not np.all(np.isfinite(q)) or np.max(np.abs(np.linalg.norm(q, axis=-1) - 1.0)) > L.QUAT_NORM_TOL:
        return "rotations not finite unit quaternions"
    if not _finite_within(m.root_positions, L.MAX_COORDINATE):
        return "root positions not finite or beyond 1,000 m"
    if not _finite_within(m.skeleton.offsets[1:], L.MAX_OFFSET):
        return "skeleton offsets not finite or beyond 10 m"
    if any(not _finite_within(s.offset, L.MAX_OFFSET) for s in m.skeleton.sites):
        return "site offsets not finite or beyond 10 m"
    if not L.MOTION_RATE[0] <= m.rate <= L.MOTION_RATE[1]:
        return f"rate {m.rate} outside the plausible range"
    if not np.all(np.isfinite(m.positions())):
        return "forward kinematics not finite"
    return None


def spec_garbage(spec) -> str | None:
    checks = [(L.PITCH, spec.pitch, "pitch"), (L.PAD_RATE, spec.rate, "rate"),
              (L.SATURATION_KPA, spec.saturation_kpa, "saturation"),
              ((-L.MAX_COORDINATE, L.MAX_COORDINATE), spec.x0, "x0"),
              ((-L.MAX_COORDINATE, L.MAX_COORDINATE), spec.z0, "z0"),
              ((0, spec.saturation_kpa), spec.threshold_kpa, "threshold")]
    for (lo, hi), v, what in checks:
        if isinstance(v, bool) or not (math.isfinite(v) and lo <= v <= hi):
            return f"pad {what} {v!r} implausible"
    if not (1 <= spec.rows <= L.MAX_GRID_SIDE and 1 <= spec.cols <= L.MAX_GRID_SIDE and 1 <= spec.levels <= 255):
        return "pad grid or levels implausible"
    return None


def _timestamps_garbage(ts) -> str | None:
    ts = np.asarray(ts, dtype=float)
    if not np.all(np.isfinite(ts)) or (ts.size > 1 and np.any(np.diff(ts) <= 0)):
        return "timestamps not finite and increasing"
    return None


def pressure_garbage(seq) -> str | None:
    if seq.frames.dtype != np.uint8 or int(seq.frames.max(initial=0)) > seq.spec.levels:
        return "frames not uint8 levels of the spec"
    return spec_garbage(seq.spec) or _timestamps_garbage(seq.timestamps)


def field_garbage(f) -> str | None:
    v = np.asarray(f.values, dtype=float)
    known = v[~np.isnan(v)]
    if not np.all(np.isfinite(known)) or (known.size and (known.min() < 0 or known.max() > L.MAX_KPA)):
        return "pressure values not finite in 0..100,000 kPa"
    for what, x, (lo, hi) in (("row pitch", f.row_pitch, L.PITCH), ("col pitch", f.col_pitch, L.PITCH),
                              ("rate", f.rate, (1.0, 1.0) if f.get("format") == "mun104-csv" else L.PAD_RATE)):
        if not (math.isfinite(x) and lo <= x <= hi):
            return f"{what} {x!r} implausible"
    return _timestamps_garbage(f.timestamps)


def skeleton_garbage(sk) -> str | None:
    if not _finite_within(sk.offsets[1:], L.MAX_OFFSET) or any(not _finite_within(s.offset, L.MAX_OFFSET)
                                                                for s in sk.sites):
        return "offsets not finite or beyond 10 m"
    for b in getattr(sk, "bones", ()):
        if abs(np.linalg.norm(b.direction) - 1.0) > 1e-9 or not (math.isfinite(b.length) and b.length >= 0):
            return f"bone {b.name}: direction not unit or length not finite"
    q = np.asarray(getattr(sk, "axis_quats", np.array([[0, 0, 0, 1.0]])))
    if not np.all(np.isfinite(q)):
        return "axis rotations not finite"
    if not _finite_within(np.asarray(getattr(sk, "root_position", (0, 0, 0))) * getattr(sk, "length_scale", 1.0),
                          L.MAX_COORDINATE):
        return "root position beyond 1,000 m"
    return None


def _meta_garbage(meta) -> str | None:
    for k, v in meta:
        for x in (v if isinstance(v, (list, tuple)) else [v]):
            if isinstance(x, float) and not math.isfinite(x):
                return f"meta {k} not finite"
    return None


def database_garbage(db) -> str | None:
    for t in db.takes:
        foot = t.motion.skeleton.foot
        if foot is not None and not all(isinstance(x, float) and lo <= x <= hi for x, (lo, hi) in
                                        ((foot.length, L.FOOT_LENGTH), (foot.width, L.FOOT_WIDTH),
                                         (foot.ankle_height, L.ANKLE_HEIGHT))):
            return "foot geometry implausible"
        for problem in (motion_garbage(t.motion), pressure_garbage(t.pressure), _meta_garbage(t.meta),
                        *(_meta_garbage(s.meta) for s in t.segments)):
            if problem:
                return f"take {t.name}: {problem}"
        if any(s.end > t.motion.n_frames for s in t.segments):
            return "a segment past the take"
    return _meta_garbage(db.meta)
