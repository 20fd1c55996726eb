"""ASF/AMC reading (footsee.io.asf_amc) and the mocap folder loader (footsee.io.loader), on small texts.

Known answers are worked out by hand in the comments; an independent FK written
directly in ASF terms (bone ends, ``G_b = G_p C M C^-1``, rotation matrices,
no scipy Euler) checks the mapping onto :class:`Skeleton` on random frames.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from footsee.errors import FormatError
from footsee.io.asf_amc import amc as asf_amc  # the AMC parsers (fast and line by line)
from footsee.io.asf_amc import AsfSkeleton, read_amc, read_asf, read_asf_amc
from footsee.io.loader import find_takes, load_takes

U = 0.0254 / 0.45  # metres per file unit at ":units length 0.45"

ASF = """# tiny ASF for tests
:version 1.10
:name TEST
:units
  mass 1.0
  length 0.45
  angle deg
:documentation
   a hip, a two-bone leg and a back
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name lhip
     direction 1 0 0
     length 4.5
     axis 0 0 0  XYZ
  end
  begin
     id 2
     name lfemur
     direction 0 -1 0
     length 9
     axis 0 90 0  XYZ
    dof rx
    limits (-160.0 20.0)
  end
  begin
     id 3
     name ltibia
     direction 0 -1 0
     length 9
     axis 0 0 0  XYZ
    dof rx ry rz
    limits (-10.0 170.0)
           (-10.0 10.0)
           (-10.0 10.0)
  end
  begin
     id 4
     name back
     direction 0 2 0
     length 4.5
     axis 0 0 0  XYZ
    dof rz rx
  end
:hierarchy
  begin
    root lhip back
    lhip lfemur
    lfemur ltibia
  end
"""

AMC = """#!OML:ASF F:\\f\xfcr Bonn\\test.asf
:FULLY-SPECIFIED
:DEGREES
1
root 0 20 0 0 0 0
lfemur 0
ltibia 0 0 0
back 0 0
2
root 9 20 -9 0 0 0
lfemur 90
ltibia 90 90 0
back 90 90
"""


def _write(path, text: str, crlf: bool = True):
    data = text.replace("\n", "\r\n") if crlf else text
    path.write_bytes(data.encode("latin-1"))
    return path


@pytest.fixture()
def files(tmp_path):
    asf = _write(tmp_path / "HDM_tt.asf", ASF, crlf=False)
    amc = _write(tmp_path / "HDM_tt_test_001_120.amc", AMC)
    return asf, amc




# ---------------------------------------------------------------------------
# Known answers
# ---------------------------------------------------------------------------

def test_skeleton_structure_and_units(files):
    sk = read_asf(files[0])
    assert isinstance(sk, AsfSkeleton)
    assert sk.names == ("root", "lhip", "lfemur", "ltibia", "back")
    assert sk.parents == (-1, 0, 1, 2, 0)
    # 4.5 units = 10 inches = 0.254 m; 9 units = 0.508 m.
    np.testing.assert_allclose(sk.offsets, [[0, 0, 0], [0, 0, 0], [0.254, 0, 0], [0, -0.508, 0], [0, 0, 0]], atol=1e-12)
    ends = {s.name: (s.joint, s.offset) for s in sk.sites}
    assert set(ends) == {"ltibia_end", "back_end"}
    assert ends["ltibia_end"][0] == 3 and np.allclose(ends["ltibia_end"][1], (0, -0.508, 0))
    # The back's direction (0 2 0) is normalized.
    assert ends["back_end"][0] == 4 and np.allclose(ends["back_end"][1], (0, 0.254, 0))
    assert sk.bones[2].dofs == ("rx", "ry", "rz") and sk.bones[3].dofs == ("rz", "rx")
    assert dict(sk.roles)["pelvis"] == "root" and dict(sk.roles)["knee_l"] == "ltibia"


def test_hand_computed_frames(files):
    m = read_asf_amc(*files)
    assert m.n_frames == 2 and m.rate == 120.0 and m.name == "HDM_tt_test_001_120"
    pos = m.positions()
    sites = m.site_positions()  # ltibia_end, back_end
    y = 20 * U
    # Frame 1: every rotation identity, root at (0, 20, 0) units.
    np.testing.assert_allclose(pos[0], [[0, y, 0], [0, y, 0], [0.254, y, 0], [0.254, y - 0.508, 0], [0, y, 0]], atol=1e-12)
    np.testing.assert_allclose(sites[0], [[0.254, y - 1.016, 0], [0, y + 0.254, 0]], atol=1e-12)
    # Frame 2. Root at (9, 20, -9) units = (0.508, y, -0.508).
    # lfemur: C = Ry(90), M = Rx(90), so L = C M C^-1 = 90 deg about C x = -z: Rz(-90),
    # which turns the femur (0, -0.508, 0) into (-0.508, 0, 0).
    # ltibia: dof rx ry rz = (90, 90, 0): M = Rz(0) Ry(90) Rx(90); (0,-1,0) -Rx-> (0,0,-1) -Ry-> (-1,0,0),
    # then the femur's Rz(-90) turns (-1,0,0) into (0,1,0): the shank points up.
    # back: dof rz rx = (90, 90): M = Rx(90) Rz(90); (0,1,0) -Rz-> (-1,0,0) -Rx-> (-1,0,0).
    r = np.array([0.508, y, -0.508])
    np.testing.assert_allclose(pos[1, 0], r, atol=1e-12)
    np.testing.assert_allclose(pos[1, 2], r + [0.254, 0, 0], atol=1e-12)
    np.testing.assert_allclose(pos[1, 3], r + [0.254 - 0.508, 0, 0], atol=1e-12)
    np.testing.assert_allclose(sites[1, 0], r + [0.254 - 0.508, 0.508, 0], atol=1e-12)
    np.testing.assert_allclose(sites[1, 1], r + [-0.254, 0, 0], atol=1e-12)


def _elem(axis: str, deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def _asf_fk(sk: AsfSkeleton, root_vals, bone_vals):
    """Bone start/end points straight from ASF semantics, with rotation matrices."""
    def euler(order, angles):
        R = np.eye(3)
        for a, v in zip(order, angles):
            R = _elem(a, v) @ R  # each listed rotation applied after the previous ones
        return R

    G = {"root": euler("xyz", root_vals[3:])}
    start = {}
    end = {"root": np.asarray(root_vals[:3]) * U}
    parent = {b.name: sk.names[sk.parents[j]] for j, b in enumerate(sk.bones, start=1)}
    for b in sk.bones:
        C = euler(b.axis_order.lower(), b.axis)
        M = euler("".join(d[1] for d in b.dofs), bone_vals.get(b.name, ()))
        G[b.name] = G[parent[b.name]] @ C @ M @ C.T
        start[b.name] = end[parent[b.name]]
        end[b.name] = start[b.name] + G[b.name] @ (np.array(b.direction) * b.length * U)
    return start, end


def test_random_frames_match_asf_semantics(files, tmp_path):
    sk = read_asf(files[0])
    rng = np.random.default_rng(3)
    frames, expect = [], []
    for i in range(1, 6):
        rv = np.concatenate([rng.uniform(-20, 20, 3), rng.uniform(-180, 180, 3)])
        bv = {"lfemur": rng.uniform(-90, 90, 1), "ltibia": rng.uniform(-90, 90, 3), "back": rng.uniform(-90, 90, 2)}
        frames.append(f"{i}\nroot " + " ".join(f"{v:.6f}" for v in rv) + "\n"
                      + "".join(f"{k} " + " ".join(f"{x:.6f}" for x in v) + "\n" for k, v in bv.items()))
        expect.append(_asf_fk(sk, np.round(rv, 6), {k: np.round(v, 6) for k, v in bv.items()}))
    amc = _write(tmp_path / "rand.amc", ":FULLY-SPECIFIED\n:DEGREES\n" + "".join(frames))
    m = read_amc(amc, sk)
    pos, sites = m.positions(), m.site_positions()
    for t, (start, end) in enumerate(expect):
        for b in ("lhip", "lfemur", "ltibia", "back"):
            np.testing.assert_allclose(pos[t, sk.index(b)], start[b], atol=1e-9)
        np.testing.assert_allclose(sites[t, 0], end["ltibia"], atol=1e-9)
        np.testing.assert_allclose(sites[t, 1], end["back"], atol=1e-9)


def test_irregular_bone_order_takes_the_slow_path_with_same_result(files, tmp_path):
    sk = read_asf(files[0])
    regular = read_amc(files[1], sk)
    shuffled = AMC.replace("lfemur 90\nltibia 90 90 0\nback 90 90\n", "back 90 90\nltibia 90 90 0\nlfemur 90\n")
    raw = shuffled.replace("\n", "\r\n").encode("latin-1")
    assert asf_amc._parse_fast(raw, sk) is None  # not the regular layout
    m = read_amc(_write(tmp_path / "shuffled.amc", shuffled), sk)
    np.testing.assert_allclose(m.quats(), regular.quats(), atol=1e-15)
    np.testing.assert_allclose(m.root_positions, regular.root_positions, atol=1e-15)


def test_fast_and_slow_parsers_agree(files):
    sk = read_asf(files[0])
    raw = files[1].read_bytes()
    fast = asf_amc._parse_fast(raw, sk)
    slow = asf_amc._parse_slow(raw, sk, files[1])
    assert fast is not None
    assert set(fast[0]) == set(slow[0])
    for k in fast[0]:
        np.testing.assert_array_equal(fast[0][k], slow[0][k])
    assert list(fast[1]) == list(slow[1]) == [1, 2] and fast[2] is slow[2] is True


def test_radians_header(files, tmp_path):
    sk = read_asf(files[0])
    text = AMC.replace(":DEGREES", ":RADIANS").replace("lfemur 90", f"lfemur {np.pi / 2!r}")
    text = text.replace("ltibia 90 90 0", f"ltibia {np.pi / 2!r} {np.pi / 2!r} 0").replace("back 90 90", f"back {np.pi / 2!r} {np.pi / 2!r}")
    m = read_amc(_write(tmp_path / "rad.amc", text), sk)
    np.testing.assert_allclose(m.positions(), read_amc(files[1], sk).positions(), atol=1e-12)


# ---------------------------------------------------------------------------
# Bad files
# ---------------------------------------------------------------------------

AMC_CASES = [
    # (what, old text, new text, message, the offending line exactly)
    ("unknown joint", "back 90 90", "bogus 90 90", r"unknown joint 'bogus'", "bogus 90 90"),
    ("too few values", "ltibia 90 90 0", "ltibia 90 90", r"needs 3 values, got 2", "ltibia 90 90"),
    ("too many values", "lfemur 90", "lfemur 90 1", r"needs 1 values, got 2", "lfemur 90 1"),
    ("non-numeric", "lfemur 90", "lfemur ninety", r"'ninety' is not a number", "lfemur ninety"),
    ("not finite", "lfemur 90", "lfemur nan", r"not finite", "lfemur nan"),
    ("repeated joint", "back 90 90", "lfemur 90", r"appears twice", "lfemur 90"),
    ("frame numbers", "\n2\n", "\n4\n", r"frame number 4 does not follow 1", "4"),
    ("data before frames", ":DEGREES", ":DEGREES\nroot 1 2 3 4 5 6", r"expected a frame number", "root 1 2 3 4 5 6"),
    ("header after frames", "\n2\n", "\n:DEGREES\n2\n", r"header keyword ':DEGREES' after the first frame", ":DEGREES"),
    ("huge frame number", "\n2\n", "\n99999999999999999999\n", r"frame number", "99999999999999999999"),
]


def _replace_last(text: str, old: str, new: str) -> str:
    i = text.rindex(old)
    return text[:i] + new + text[i + len(old):]


@pytest.mark.parametrize("what, old, new, message, line", AMC_CASES, ids=[c[0] for c in AMC_CASES])
def test_bad_amc_names_the_line(files, tmp_path, what, old, new, message, line):
    sk = read_asf(files[0])
    assert old in AMC
    text = _replace_last(AMC, old, new)  # in frame 2, so that frame 1 is fine
    path = _write(tmp_path / "bad.amc", text)
    with pytest.raises(FormatError, match=message) as ei:
        read_amc(path, sk)
    err = ei.value
    assert err.path == str(path)
    expect = max(i for i, l in enumerate(text.split("\n"), start=1) if l.strip() == line)
    assert err.line == expect, (err.line, expect, str(err))
    assert f"line {expect}:" in str(err)


def test_missing_joint_in_frame(files, tmp_path):
    sk = read_asf(files[0])
    text = AMC.replace("back 0 0\n", "")
    with pytest.raises(FormatError, match=r"frame 1 has no values for joint 'back'") as ei:
        read_amc(_write(tmp_path / "bad.amc", text), sk)
    assert ei.value.line == 4  # the frame's number line


def test_no_frames(files, tmp_path):
    sk = read_asf(files[0])
    with pytest.raises(FormatError, match="no frames"):
        read_amc(_write(tmp_path / "empty.amc", ":FULLY-SPECIFIED\n:DEGREES\n"), sk)


def test_missing_files(tmp_path, files):
    with pytest.raises(FormatError, match="no such file") as ei:
        read_asf(tmp_path / "nope.asf")
    assert ei.value.path.endswith("nope.asf") and ei.value.line is None
    with pytest.raises(FormatError, match="no such file"):
        read_amc(tmp_path / "nope.amc", read_asf(files[0]))


ASF_CASES = [
    ("no bonedata", lambda t: t[:t.index(":bonedata")] + t[t.index(":hierarchy"):], r"no :bonedata section", None),
    ("truncated", lambda t: t[:t.index("name ltibia")], r"file ends inside this bone block", "begin\n     id 3"),
    ("no hierarchy", lambda t: t[:t.index(":hierarchy")], r"no :hierarchy", None),
    ("unclosed hierarchy", lambda t: t[:t.rindex("end")], r"not closed", None),
    ("unknown parent", lambda t: t.replace("lfemur ltibia", "lfemurx ltibia"), r"unknown parent 'lfemurx'", "lfemurx ltibia"),
    ("unknown child", lambda t: t.replace("lhip lfemur", "lhip lfemur knee"), r"unknown bone 'knee'", "lhip lfemur knee"),
    ("two parents", lambda t: t.replace("root lhip back", "root lhip back ltibia"), r"'ltibia' has two parents", "lfemur ltibia"),
    ("unreachable", lambda t: t.replace("    lfemur ltibia\n", ""), r"'ltibia' has no parent", "begin\n     id 3"),
    ("non-numeric length", lambda t: t.replace("length 9\n     axis 0 0 0", "length nine\n     axis 0 0 0"), r"'nine' is not a number", "length nine"),
    ("short direction", lambda t: t.replace("direction 1 0 0", "direction 1 0"), r"expected 3 numbers, got 2", "direction 1 0"),
    ("bad dof", lambda t: t.replace("dof rz rx", "dof rz rq"), r"unknown dof 'rq'", "dof rz rq"),
    ("translation dof", lambda t: t.replace("dof rz rx", "dof rz tx"), r"translation dof 'tx'", "dof rz tx"),
    ("duplicate bone", lambda t: t.replace("name back", "name lhip"), r"'lhip' defined twice", "begin\n     id 4"),
    ("no direction", lambda t: t.replace("direction 0 2 0\n", ""), r"has no direction", "begin\n     id 4"),
    ("zero direction", lambda t: t.replace("direction 0 2 0", "direction 0 0 0"), r"zero direction", "begin\n     id 4"),
    ("bad axis", lambda t: t.replace("axis 0 90 0  XYZ", "axis 0 90 0  XYQ"), r"axis", "axis 0 90 0  XYQ"),
    ("unknown keyword", lambda t: t.replace("id 2", "colour red"), r"unknown bone keyword 'colour'", "colour red"),
    ("bad units", lambda t: t.replace("length 0.45", "length -1"), r"outside the plausible range", "length -1"),
    ("huge direction", lambda t: t.replace("direction 0 2 0", "direction 0 1e308 0", 1), r"beyond the plausible",
     "direction 0 1e308 0"),
    ("bone named root", lambda t: t.replace("name back", "name root"), r"may not be called 'root'", "name root"),
]


@pytest.mark.parametrize("what, mutate, message, where", ASF_CASES, ids=[c[0] for c in ASF_CASES])
def test_bad_asf_names_file_and_line(tmp_path, what, mutate, message, where):
    text = mutate(ASF)
    assert text != ASF
    path = _write(tmp_path / "bad.asf", text)
    with pytest.raises(FormatError, match=message) as ei:
        read_asf(path)
    err = ei.value
    assert err.path == str(path) and err.line is not None
    if where is not None:
        first = where.split("\n")[0]
        lines = text.split("\n")
        cands = [i for i, l in enumerate(lines, 1) if first in l and (len(where.split("\n")) == 1 or where.split("\n")[1] in lines[i])]
        assert err.line in cands, (err.line, cands, str(err))


# ---------------------------------------------------------------------------
# Fuzzing: garbage in -> FormatError or a result, nothing else, never a hang
# ---------------------------------------------------------------------------

def _mutate(text: str, ops) -> str:
    lines = text.split("\n")
    for kind, i, payload in ops:
        if not lines:
            break
        i %= len(lines)
        if kind == "drop":
            del lines[i]
        elif kind == "dup":
            lines.insert(i, lines[i])
        elif kind == "swap":
            j = (i + 1) % len(lines)
            lines[i], lines[j] = lines[j], lines[i]
        elif kind == "token":
            toks = lines[i].split()
            if toks:
                toks[len(payload) % len(toks)] = payload
                lines[i] = " ".join(toks)
        elif kind == "insert":
            lines.insert(i, payload)
        elif kind == "truncate":
            cut = sum(len(l) + 1 for l in lines[:i]) + len(payload)
            return "\n".join(lines)[:cut]
    return "\n".join(lines)


_payload = st.one_of(
    st.text(alphabet=st.characters(min_codepoint=1, max_codepoint=255), max_size=12),
    st.sampled_from(["1e400", "-inf", "nan", "begin", "end", ":bonedata", ":hierarchy", "root", "lfemur",
                     "dof rx rx", "0", "99999999999999999999", "XYZ", "(", "#", "1", "2", "3"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
_ops = st.lists(st.tuples(st.sampled_from(["drop", "dup", "swap", "token", "insert", "truncate"]),
                          st.integers(0, 200), _payload), min_size=1, max_size=6)
_fuzz = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@_fuzz
@given(ops=_ops)
def test_fuzz_asf(tmp_path, ops):
    path = tmp_path / "fuzz.asf"
    path.write_bytes(_mutate(ASF, ops).encode("latin-1"))
    try:
        sk = read_asf(path)
    except FormatError as e:
        assert "fuzz.asf" in str(e)
        return
    assert isinstance(sk, AsfSkeleton) and np.all(np.isfinite(sk.offsets))


@_fuzz
@given(ops=_ops, crlf=st.booleans())
@example(ops=[("drop", 0, ""), ("token", 3, "00100000")], crlf=False)  # parses, then refused as implausible
def test_fuzz_amc(tmp_path, ops, crlf):
    sk = read_asf(_write(tmp_path / "t.asf", ASF))
    text = _mutate(AMC, ops)
    path = _write(tmp_path / "fuzz.amc", text, crlf=crlf)
    raw = path.read_bytes()
    try:
        m = read_amc(path, sk)
    except FormatError as e:
        assert "fuzz.amc" in str(e)
        fast = asf_amc._parse_fast(raw, sk)
        if fast is not None:  # the fast path parsed it: the slow one parses the same, and the plausibility check refuses
            slow = asf_amc._parse_slow(raw, sk, path)
            for k in slow[0]:
                np.testing.assert_array_equal(fast[0][k], slow[0][k])
            with pytest.raises(FormatError):
                asf_amc._check_values(fast[0], sk, path)
        return
    assert np.all(np.isfinite(m.quats())) and np.all(np.isfinite(m.root_positions))
    fast = asf_amc._parse_fast(raw, sk)
    if fast is not None:  # both parsers agree where the fast one applies
        slow = asf_amc._parse_slow(raw, sk, path)
        for k in slow[0]:
            np.testing.assert_array_equal(fast[0][k], slow[0][k])


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.binary(max_size=400))
def test_fuzz_random_bytes(tmp_path, data):
    sk = read_asf(_write(tmp_path / "t.asf", ASF))
    for name, reader in (("g.amc", lambda p: read_amc(p, sk)), ("g.asf", read_asf)):
        path = tmp_path / name
        path.write_bytes(data)
        try:
            reader(path)
        except FormatError:
            pass


# ---------------------------------------------------------------------------
# Loader on a generated folder
# ---------------------------------------------------------------------------

def test_loader_pairs_amc_with_actor_asf(tmp_path):
    _write(tmp_path / "HDM_tt.asf", ASF)
    _write(tmp_path / "HDM_tt_walk_001_120.amc", AMC)
    sub = tmp_path / "more"
    sub.mkdir()
    _write(sub / "HDM_xy.asf", ASF)
    _write(sub / "HDM_xy_hop_002_120.amc", AMC)
    refs = find_takes(tmp_path)
    assert [r.name for r in refs] == ["HDM_tt_walk_001_120", "HDM_xy_hop_002_120"]
    assert [r.performer for r in refs] == ["tt", "xy"]
    assert [r.skeleton.name for r in refs] == ["HDM_tt.asf", "HDM_xy.asf"]
    assert all(r.kind == "amc" and r.rate == 120.0 for r in refs)
    motions = load_takes(tmp_path, common=False, progress=False)
    assert [m.name for m in motions] == ["HDM_tt_walk_001_120", "HDM_xy_hop_002_120"]
    assert [m.performer for m in motions] == ["tt", "xy"]
    assert all(m.n_frames == 2 and m.rate == 120.0 for m in motions)


def test_loader_missing_asf_is_a_format_error(tmp_path):
    _write(tmp_path / "HDM_zz_kick_001_120.amc", AMC)
    with pytest.raises(FormatError, match=re.escape("expected HDM_zz.asf")) as ei:
        find_takes(tmp_path)
    assert ei.value.path.endswith("HDM_zz_kick_001_120.amc")
    with pytest.raises(FormatError, match="not found"):
        find_takes(tmp_path / "absent")
