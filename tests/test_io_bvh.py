"""BVH read/write (footsee.io.bvh): conventions, round trips, the real Bandai takes, errors, fuzzing."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from footsee.errors import FormatError, ValidationError
from footsee.io.bvh import (BANDAI_ROLES, ROTATION_ORDERS, BvhTake, format_bvh, parse_bvh, read_bvh, read_bvh_take,
                            write_bvh)
from footsee.motion import Motion
from footsee.skeleton import common_skeleton

sys.path.insert(0, str(Path(__file__).parent))
from fixtures_bvh import (SMALL_BVH, elementary, fixture_skeleton, independent_fk,  # noqa: E402
                          line_of, random_motion)


def _one_joint_bvh(channels: str, values: str, frame_time: str = "0.0166666667") -> str:
    n = len(channels.split())
    return (f"HIERARCHY\nROOT r\n{{\n OFFSET 0 0 0\n CHANNELS {n} {channels}\n JOINT c\n {{\n"
            f"  OFFSET 0 0 100\n  CHANNELS 0\n  End Site\n  {{\n   OFFSET 0 0 0\n  }}\n }}\n}}\n"
            f"MOTION\nFrames: 1\nFrame Time: {frame_time}\n{values}\n")


# -- conventions: hand-computed answers -----------------------------------------------------

@pytest.mark.parametrize("order", ROTATION_ORDERS)
def test_rotation_channels_are_intrinsic_in_channel_order(order):
    angles = (25.0, -40.0, 70.0)
    chans = " ".join(f"{a}rotation" for a in order)
    take = parse_bvh(_one_joint_bvh(chans, " ".join(map(str, angles))))
    expected = elementary(order[0], angles[0]) @ elementary(order[1], angles[1]) @ elementary(order[2], angles[2])
    got = take.motion.rotations[0].as_matrix()[0]
    assert np.allclose(got, expected, atol=1e-12)
    assert take.rotation_orders[0] == order


def test_hand_computed_fk_zxy():
    # Rz(90) Rx(90) applied to the child's offset (0, 0, 1 m): Rx takes +Z to -Y, Rz takes -Y to +X.
    text = _one_joint_bvh("Xposition Yposition Zposition Zrotation Xrotation Yrotation", "10 20 30 90 90 0")
    m = parse_bvh(text).motion
    pos = m.positions()[0]
    assert np.allclose(pos[0], [0.1, 0.2, 0.3])
    assert np.allclose(pos[1], [0.1 + 1.0, 0.2, 0.3], atol=1e-12)
    assert m.rate == 60.0  # 0.0166666667 snapped to 1/60


def test_units_scale_and_names(tmp_path):
    path = tmp_path / "walk_take.bvh"
    path.write_text(SMALL_BVH)
    m = read_bvh(path)
    assert m.name == "walk_take" and m.skeleton.name == "Hips"
    assert m.skeleton.names == ("Hips", "Spine", "Head", "Leg")
    assert m.skeleton.parents == (-1, 0, 1, 0)
    assert np.allclose(m.skeleton.offsets[2], [0, 0.40, 0])
    assert [(s.name, s.joint, s.offset) for s in m.skeleton.sites] == [
        ("Head_end", 2, (0.0, 0.15, 0.0)), ("Leg_end", 3, (0.0, -0.80, 0.0))]
    assert np.allclose(m.root_positions[2], [0.02, 0.92, 0.04])
    assert m.rate == 30.0 and m.n_frames == 3
    inches = read_bvh(path, scale=0.0254)
    assert np.allclose(inches.skeleton.offsets, m.skeleton.offsets / 0.01 * 0.0254)


def test_position_channels_replace_the_offset():
    text = _one_joint_bvh("Xposition Yposition Zposition Zrotation Xrotation Yrotation", "0 0 0 0 0 0")
    # Give the child 6 channels that differ from its OFFSET: they replace it.
    text = text.replace("CHANNELS 0", "CHANNELS 3 Zposition Xposition Yposition").replace(
        "0 0 0 0 0 0\n", "0 0 0 0 0 0 5 1 2\n")
    take = parse_bvh(text)
    assert np.allclose(take.positions()[0, 1], [0.01, 0.02, 0.05])
    assert np.allclose(take.translations["c"], [[0.01, 0.02, 0.05]])
    assert take.folded == "c"  # the root's only child: folded into the root, FK exact
    assert np.allclose(take.motion.positions()[0, 1], [0.01, 0.02, 0.05])


# -- round trips ------------------------------------------------------------------------------

def test_roundtrip_all_orders_mixed_channels(tmp_path):
    rng = np.random.default_rng(7)
    sk, orders, channels = fixture_skeleton(rng)
    assert set(orders.values()) == set(ROTATION_ORDERS) and set(channels.values()) == {3, 6}
    m = random_motion(sk, 40, rng)
    path = write_bvh(m, tmp_path / "fixture.bvh", rotation_orders=orders, channels=channels)
    take = read_bvh_take(path)
    back = take.motion
    # BVH lists joints depth first: the same joints and tree, perhaps in another order
    assert sorted(back.skeleton.names) == sorted(sk.names) and back.skeleton.names != sk.names
    idx = [back.skeleton.index(n) for n in sk.names]
    assert [back.skeleton.names[p] if p >= 0 else None for p in np.array(back.skeleton.parents)[idx]] == [
        sk.names[p] if p >= 0 else None for p in sk.parents]
    assert tuple(take.rotation_orders[i] for i in idx) == tuple(orders[n] for n in sk.names)
    assert tuple(len(take.channels[i]) for i in idx) == tuple(channels[n] for n in sk.names)
    assert take.translations == {}  # 6-channel joints wrote their offsets
    assert back.rate == pytest.approx(60.0)
    assert np.abs(back.positions()[:, idx] - m.positions()).max() < 1e-6
    by_name = {s.name: i for i, s in enumerate(back.skeleton.sites)}
    sidx = [by_name[s.name] for s in sk.sites]
    assert np.abs(back.site_positions()[:, sidx] - m.site_positions()).max() < 1e-6


def test_roundtrip_precision_and_scale(tmp_path):
    rng = np.random.default_rng(3)
    sk, orders, _ = fixture_skeleton(rng)
    m = random_motion(sk, 5, rng)
    text = format_bvh(m, rotation_orders=orders, precision=2, scale=1.0)
    frame = text.strip().split("\n")[-1].split()
    assert all(len(v.split(".")[1]) == 2 for v in frame)
    back = parse_bvh(text, scale=1.0).motion
    idx = [back.skeleton.index(n) for n in sk.names]
    err = np.abs(back.positions()[:, idx] - m.positions()).max()
    assert 1e-5 < err < 0.05  # two decimals of metres and degrees: visibly coarser, still close


def test_varying_translations_kept_in_take():
    rng = np.random.default_rng(11)
    sk, orders, channels = fixture_skeleton(rng)
    m = random_motion(sk, 30, rng)
    j = sk.index("b1")  # 6 channels, a child of the root, which has other children: not folded
    assert channels["b1"] == 6
    tr = sk.offsets[j] + rng.normal(0, 0.05, size=(30, 3))
    take = parse_bvh(format_bvh(m, rotation_orders=orders, channels=channels, translations={"b1": tr}))
    assert take.folded is None and set(take.translations) == {"b1"}
    assert np.abs(take.translations["b1"] - tr).max() < 1e-7
    offs_t = np.broadcast_to(sk.offsets, (30,) + sk.offsets.shape).copy()
    offs_t[:, j] = tr
    expected = independent_fk(sk.parents, offs_t, m.root_positions, m.rotations.as_matrix())
    idx = [take.motion.skeleton.index(n) for n in sk.names]
    assert np.abs(take.positions()[:, idx] - expected).max() < 1e-6
    assert np.allclose(take.motion.skeleton.offsets[idx[j]], tr.mean(axis=0), atol=1e-7)
    # the Motion's FK (mean offset) is exact away from b1's subtree and off inside it
    mp = take.motion.positions()[:, idx]
    sub = [sk.index(n) for n in ("b1", "b2", "b3")]
    rest = [i for i in range(sk.n_joints) if i not in sub]
    assert np.abs(mp[:, rest] - expected[:, rest]).max() < 1e-6
    assert np.abs(mp[:, sub] - expected[:, sub]).max() > 1e-3
    # writing the take back keeps the translations
    again = parse_bvh(format_bvh(take))
    assert np.abs(again.positions()[:, idx] - expected).max() < 1e-6


def test_write_common_skeleton_defaults():
    sk = common_skeleton(1.7)
    rng = np.random.default_rng(0)
    m = random_motion(sk, 4, rng)
    take = parse_bvh(format_bvh(m))
    assert take.rotation_orders == ("ZXY",) * sk.n_joints
    assert [len(c) for c in take.channels] == [6] + [3] * (sk.n_joints - 1)
    idx = [take.motion.skeleton.index(n) for n in sk.names]
    assert np.abs(take.motion.positions()[:, idx] - m.positions()).max() < 1e-6
    # leaves get End Sites; the foot sites have no place in BVH
    leaves = {sk.names[j] for j in range(sk.n_joints) if not sk.children(j)}
    assert {s.name for s in take.motion.skeleton.sites} == {f"{n}_end" for n in leaves}


def test_write_rejects_bad_arguments():
    rng = np.random.default_rng(1)
    sk, _, _ = fixture_skeleton(rng)
    m = random_motion(sk, 3, rng)
    with pytest.raises(ValidationError, match="root moves"):
        format_bvh(m, channels=3)
    with pytest.raises(ValidationError, match="rotation order"):
        format_bvh(m, rotation_orders="XYX")
    with pytest.raises(ValidationError, match="no position channels"):
        format_bvh(m, translations={"a2": np.zeros((3, 3))})
    with pytest.raises(ValidationError, match="lacks"):
        format_bvh(m, channels={"nope": 6})
    still = Motion(sk, m.rotations, np.tile(m.root_positions[:1], (3, 1)), 60.0)
    back = parse_bvh(format_bvh(still, channels=3)).motion  # a still root fits in its OFFSET
    idx = [back.skeleton.index(n) for n in sk.names]
    assert np.abs(back.positions()[:, idx] - still.positions()).max() < 1e-6


# -- the real Bandai takes ----------------------------------------------------------------------

@pytest.mark.shared
def test_bandai_takes_load_plausibly(bandai_dir):
    files = sorted(Path(bandai_dir).glob("*.bvh"))
    assert len(files) >= 10
    for f in files:
        take = read_bvh_take(f)
        m = take.motion
        sk = m.skeleton
        assert sk.n_joints == 22 and m.rate == 30.0 and len(sk.sites) == 5, f.name
        assert m.n_frames == int(f.read_text().split("Frames:")[1].split()[0])
        assert all(len(c) == 6 for c in take.channels)
        # every non-root joint's position channels are its offset, except Hips, folded into the root
        assert take.folded == "Hips" and set(take.translations) == {"Hips"}
        pos, exact = m.positions(), take.positions()
        assert np.abs(pos[:, 1:] - exact[:, 1:]).max() < 1e-9
        sites = m.site_positions()
        head = sites[:, [s.name for s in sk.sites].index("Head_end"), 1]
        feet = sites[:, [i for i, s in enumerate(sk.sites) if s.name.startswith("Toes")], 1]
        assert -0.03 < feet.min() < 0.10, f.name  # toes touch the floor (metres, not cm)
        assert 1.3 < head.max() < 1.9, f.name
        assert np.all(head > pos[:, sk.index("Hips"), 1] + 0.3)
        # stature from the leg (thigh + shank = 0.491 H, Winter 2009): a human adult
        leg = sk.bone_lengths()[[sk.index("LowerLeg_L"), sk.index("Foot_L")]].sum()
        assert 1.5 < leg / 0.491 < 1.9
        # left is +X in the first frame (DESIGN.md: +X is the avatar's left)
        assert pos[0, sk.index("UpperLeg_L"), 0] > pos[0, sk.index("UpperLeg_R"), 0]
        hips = pos[:, sk.index("Hips")]
        speed = np.linalg.norm(np.diff(hips, axis=0), axis=1) * m.rate
        assert speed.max() < 6.0, f.name


@pytest.mark.shared
def test_bandai_roles(bandai_dir):
    f = sorted(Path(bandai_dir).glob("*.bvh"))[0]
    m = read_bvh(f, roles=BANDAI_ROLES)
    for role in ("hip", "knee", "ankle", "toe", "clavicle", "shoulder", "elbow", "wrist"):
        assert m.joint(role, "left") != m.joint(role, "right")
    pos = m.positions()[0]
    assert pos[m.joint("ankle", "left"), 0] > pos[m.joint("ankle", "right"), 0]  # left is +X
    chain = [m.joint(r, "left") for r in ("hip", "knee", "ankle")]
    assert pos[chain[0], 1] > pos[chain[1], 1] > pos[chain[2], 1] > 0  # hip above knee above ankle
    assert m.skeleton.parents[m.joint("knee", "left")] == m.joint("hip", "left")
    assert pos[m.joint("head"), 1] > pos[m.joint("chest"), 1] > pos[m.joint("pelvis"), 1]


@pytest.mark.shared
def test_bandai_take_roundtrip(bandai_dir, tmp_path):
    f = sorted(Path(bandai_dir).glob("*walk*.bvh"))[0]
    take = read_bvh_take(f)
    again = read_bvh_take(write_bvh(take, tmp_path / f.name))
    assert again.channels == take.channels and again.folded == "Hips"
    assert np.abs(again.positions() - take.positions()).max() < 1e-6
    assert np.abs(again.motion.positions() - take.motion.positions()).max() < 1e-6


# -- errors ------------------------------------------------------------------------------------

def _lines(text):
    return text.split("\n")


def _edit(text, lineno, new):
    ls = _lines(text)
    if new is None:
        del ls[lineno - 1]
    else:
        ls[lineno - 1] = new
    return "\n".join(ls)


T = SMALL_BVH
F0, F1, F2 = (line_of(T, "0 90"), line_of(T, "1 91"), line_of(T, "2 92"))
BAD_CASES = {
    # name: (bad text, expected line, message fragment)
    "truncated": (_edit(T, F2, None), F1, "truncated"),
    "truncated mid-line": (T[: T.index("2 92 4 20") + 9], F2, "has 4 values"),
    "channel count on a motion line": (_edit(T, F1, "1 91 2 10 20 30 0 10 0 5 -5 5 30 0 10 -20 0"), F1,
                                       "has 17 values"),
    "too many frames": (T + "2 92 4 20 40 60 0 10 0 10 -10 10 60 0 20 -40 0 90\n", F2 + 1, "more frame lines"),
    "non-numeric value": (_edit(T, F2, "2 92 4 20 40 60 0 10 0 10 -10 ten 60 0 20 -40 0 90"), F2,
                          "'ten' is not a number"),
    "nan value": (_edit(T, F0, "0 90 0 0 0 0 0 10 0 0 0 nan 0 0 0 0 0 0"), F0, "not finite"),
    "CHANNELS count too small": (T.replace("CHANNELS 3 Xrotation", "CHANNELS 2 Xrotation"),
                                 line_of(T, "CHANNELS 3 X"), "lists more"),
    "CHANNELS count too large": (T.replace("CHANNELS 3 Yrotation", "CHANNELS 4 Yrotation"),
                                 line_of(T, "CHANNELS 3 Y"), "channel 4 is 'End'"),
    "CHANNELS unknown": (T.replace("CHANNELS 3 Xrotation", "CHANNELS 3 Wrotation"),
                         line_of(T, "CHANNELS 3 X"), "'Wrotation'"),
    "CHANNELS repeated": (T.replace("Xrotation Yrotation Zrotation", "Xrotation Xrotation Zrotation"),
                          line_of(T, "CHANNELS 3 X"), "listed twice"),
    "CHANNELS count not a number": (T.replace("CHANNELS 3 Xrotation", "CHANNELS three Xrotation"),
                                    line_of(T, "CHANNELS 3 X"), "not an integer"),
    "CHANNELS missing": (_edit(T, line_of(T, "CHANNELS 3 Y"), None), line_of(T, "CHANNELS 3 Y"),
                         "no CHANNELS"),
    "non-numeric OFFSET": (T.replace("OFFSET 0 40 0", "OFFSET 0 forty 0"), line_of(T, "OFFSET 0 40"),
                           "not a number"),
    "OFFSET with two values": (T.replace("OFFSET 10 -5 0", "OFFSET 10 -5"), line_of(T, "OFFSET 10 -5"),
                               "needs 3 values"),
    "missing closing brace": (_edit(T, line_of(T, "MOTION") - 1, None), line_of(T, "MOTION") - 1,
                              "joint Hips opened on line 2 is not closed"),
    "missing opening brace": (_edit(T, line_of(T, "JOINT Leg") + 1, None), line_of(T, "JOINT Leg") + 1,
                              "expected '{'"),
    "missing HIERARCHY": (_edit(T, 1, None), 1, "missing HIERARCHY"),
    "missing MOTION": (_edit(T, line_of(T, "MOTION"), None), line_of(T, "MOTION"), "missing MOTION"),
    "bad frame count": (T.replace("Frames: 3", "Frames: three"), line_of(T, "Frames:"), "not an integer"),
    "zero frame time": (T.replace("Frame Time: 0.0333333", "Frame Time: 0"), line_of(T, "Frame Time"),
                        "outside the plausible range 0.0001..10 s"),
    "tiny frame time": (T.replace("Frame Time: 0.0333333", "Frame Time: 1e-300"), line_of(T, "Frame Time"),
                        "frame time 1e-300 s is outside the plausible range"),
    "huge frame count": (T.replace("Frames: 3", "Frames: 99999999999"), line_of(T, "Frames:"), "1..10,000,000"),
    "duplicate joint": (T.replace("JOINT Leg", "JOINT Spine"), line_of(T, "JOINT Leg"), "duplicate joint"),
    "empty": ("", 1, "missing HIERARCHY"),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_file_raises_format_error_with_line(case, tmp_path):
    text, line, fragment = BAD_CASES[case]
    path = tmp_path / "bad.bvh"
    path.write_text(text)
    with pytest.raises(FormatError) as info:
        read_bvh(path)
    err = info.value
    assert err.line == line, str(err)
    assert fragment in err.message
    assert str(path) in str(err) and f"line {line}" in str(err)


def test_small_bvh_is_valid():
    take = parse_bvh(T)  # the base of the cases above and of the fuzzing below
    assert isinstance(take, BvhTake) and take.motion.n_frames == 3


# -- fuzzing ------------------------------------------------------------------------------------

_POOL = ["{", "}", "JOINT", "ROOT", "End", "Site", "OFFSET", "CHANNELS", "MOTION", "HIERARCHY", "Frames:",
         "Frame", "Time:", "nan", "inf", "-1", "0", "1e309", "1e308", "7", "-0", "x", "Xrotation",
         "Zposition", "Spine", "", "6", "0.0"]
_token = st.one_of(st.sampled_from(_POOL), st.text(max_size=4))


@st.composite
def _mutated(draw):
    # Positions come from a seeded generator: hypothesis' own integers favour the
    # ends of a range, which would mostly truncate to nothing or edit line 1.
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))

    def at(n):  # an index in range(n)
        return int(rng.integers(n)) if n > 0 else 0

    text = T
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["truncate", "replace", "delete", "duplicate", "insert", "swap", "value"]))
        ls = text.split("\n")
        if kind == "value":  # a value of the motion section
            i = len(ls) - 1 - at(min(5, len(ls)))
            vals = ls[i].split(" ")
            vals[at(len(vals))] = draw(_token)
            ls[i] = " ".join(vals)
            text = "\n".join(ls)
        elif kind == "truncate":
            text = text[: at(len(text) + 1)]
        elif kind == "replace":
            toks = text.split(" ")
            toks[at(len(toks))] = draw(_token)
            text = " ".join(toks)
        elif kind == "delete":
            del ls[at(len(ls))]
            text = "\n".join(ls)
        elif kind == "duplicate":
            i = at(len(ls))
            ls.insert(i, ls[i])
            text = "\n".join(ls)
        elif kind == "insert":
            ls.insert(at(len(ls) + 1), " ".join(draw(st.lists(_token, max_size=4))))
            text = "\n".join(ls)
        else:
            i, k = at(len(ls)), at(len(ls))
            ls[i], ls[k] = ls[k], ls[i]
            text = "\n".join(ls)
    return text


def _parse_or_format_error(text):
    try:
        take = parse_bvh(text)
    except FormatError as e:
        n_lines = len(text.replace("\r\n", "\n").replace("\r", "\n").split("\n"))  # CR, LF, CRLF
        assert e.line is None or 1 <= e.line <= n_lines
        return None
    assert isinstance(take, BvhTake) and np.all(np.isfinite(take.motion.root_positions))
    return take


# The deadline only guards against a hang; each example parses a 35-line text.
@settings(max_examples=200, deadline=2000)
@given(_mutated())
def test_fuzz_mutations_raise_format_error_or_parse(text):
    _parse_or_format_error(text)


@settings(max_examples=100, deadline=2000)
@given(st.one_of(st.text(max_size=300),
                 st.lists(_token, max_size=60).map(lambda ts: "\n".join(" ".join(ts[i:i + 3])
                                                                          for i in range(0, len(ts), 3)))))
def test_fuzz_garbage_raises_format_error_or_parse(text):
    _parse_or_format_error(text)


@settings(max_examples=50, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(raw=st.binary(max_size=400))
def test_fuzz_binary_files(raw, tmp_path):
    path = tmp_path / "junk.bvh"
    path.write_bytes(raw)
    try:
        read_bvh(path)
    except FormatError as e:
        assert str(path) in str(e)
