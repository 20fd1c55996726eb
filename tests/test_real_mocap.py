"""The real takes in the shared data: every HDM05 and Bandai take loads, looks like a person,
and retargets onto the common skeleton (footsee.io.loader, footsee.io.asf_amc, footsee.retarget).

Each take is read (and retargeted) once per test session, on first use, so the
parametrized tests spread over pytest-xdist workers without reloading. Skipped
with a reason when the shared data folder is absent.

Tolerances (see footsee/retarget.py): the legs and the pelvis of both sources
and every Bandai joint are exact (float rounding, 1e-9 m); HDM05's chest and
arms carry only the change of the root -> thorax chord under ``upperback``
bending (``aim``), measured <= 6 mm over all 188 takes, tested at 1 cm; the
head also that of the ``upperneck`` chord, measured <= 12 mm, tested at 2 cm.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from footsee.io.loader import find_takes, load_take
from footsee.paths import shared_data_dir
from footsee.retarget import foot_model, mapped_position_errors, to_common
from footsee.skeleton import COMMON_JOINTS, mirror_name

J = {n: i for i, n in enumerate(COMMON_JOINTS)}
EXACT = 1e-9


def _stems(sub: str, suffix: str) -> list[str]:
    folder = shared_data_dir() / sub
    stems = sorted(p.stem for p in folder.glob(f"*{suffix}")) if folder.is_dir() else []
    return stems or ["(no shared data)"]


HDM05_TAKES = _stems("mocap/hdm05", ".amc")
BANDAI_TAKES = _stems("mocap/bandai", ".bvh")
KICKS = [t for t in HDM05_TAKES if "kickLFront" in t] or HDM05_TAKES[:1]
SQUATS = [t for t in HDM05_TAKES if "squat" in t] or HDM05_TAKES[:1]
STANDING = [t for t in BANDAI_TAKES if re.search(r"wave-both-hands|raise-up-.*-hand", t)] or BANDAI_TAKES[:1]


class _Takes:
    """Source and retargeted motions of one folder, read on first use, performer by performer
    (the feet are pooled over a performer's takes, as ``load_takes`` does)."""

    def __init__(self, folder):
        self.refs = {r.name: r for r in find_takes(folder)}
        self.skeletons: dict = {}
        self.source: dict = {}
        self.common: dict = {}
        self.feet: dict = {}

    def foot(self, performer):
        if performer not in self.feet:
            names = [n for n, r in self.refs.items() if r.performer == performer]
            for n in names:
                self.source[n] = load_take(self.refs[n], common=False, skeletons=self.skeletons)
            self.feet[performer] = foot_model([self.source[n] for n in names], self.refs[names[0]].source)
        return self.feet[performer]

    def get(self, name):
        if name not in self.refs:
            pytest.skip(f"take {name} not in the shared data")
        if name not in self.common:
            ref = self.refs[name]
            fm = self.foot(ref.performer)
            self.common[name] = to_common(self.source[name], ref.source, foot=fm)
        return self.source[name], self.common[name]


@pytest.fixture(scope="session")
def hdm05(hdm05_dir):
    return _Takes(hdm05_dir)


@pytest.fixture(scope="session")
def bandai(bandai_dir):
    return _Takes(bandai_dir)


# ---------------------------------------------------------------------------
# What is there
# ---------------------------------------------------------------------------

def test_find_takes_hdm05(hdm05_dir):
    refs = find_takes(hdm05_dir)
    assert len(refs) == 188
    assert {r.performer for r in refs} == {"bd", "bk", "dg"}
    for r in refs:
        assert r.kind == "amc" and r.rate == 120.0 and r.source == "hdm05"
        assert r.skeleton.name == f"HDM_{r.performer}.asf" and r.name.startswith(f"HDM_{r.performer}_")
    classes = {r.name.split("_")[2] for r in refs}
    assert len(classes) == 11 and "kickLFront1Reps" in classes


def test_find_takes_bandai(bandai_dir):
    refs = find_takes(bandai_dir)
    assert len(refs) == len(list(bandai_dir.glob("*.bvh"))) >= 19
    assert all(r.kind == "bvh" and r.performer == "bandai" and r.source == "bandai" for r in refs)


def test_asf_skeletons(hdm05_dir):
    from footsee.io.asf_amc import read_asf

    for actor in ("bd", "bk", "dg"):
        sk = read_asf(hdm05_dir / f"HDM_{actor}.asf")
        assert sk.n_joints == 31 and sk.names[0] == "root"
        femur = np.linalg.norm(sk.offsets[sk.index("ltibia")])  # the femur's length: hip -> knee
        assert 0.35 < femur < 0.5
        assert {s.name for s in sk.sites} >= {"ltoes_end", "rtoes_end", "head_end"}


# ---------------------------------------------------------------------------
# Every take loads and looks like a person
# ---------------------------------------------------------------------------

def _upright_first_frame(c):
    """Every take starts upright (some hops start in the air) and its feet touch the floor."""
    pos = c.positions()
    p = pos[0]
    assert p[J["head"], 1] > 1.2 and p[J["head"], 1] - p[J["pelvis"], 1] > 0.4
    for s in "lr":
        assert p[J["hip_" + s], 1] > p[J["knee_" + s], 1] > p[J["ankle_" + s], 1]
        assert -0.05 < pos[:, J["ankle_" + s], 1].min() < 0.2  # lying down puts an ankle 4 cm "below" the floor


def _left_is_left(c):
    """The performer's left is +X when facing +Z: forward = (left hip - right hip) x up
    must agree with the feet's heel -> toe direction."""
    p = c.positions()
    lateral = p[:, J["hip_l"]] - p[:, J["hip_r"]]
    fwd = np.cross(lateral, [0.0, 1.0, 0.0])
    feet = (p[:, J["toe_l"]] - p[:, J["ankle_l"]]) + (p[:, J["toe_r"]] - p[:, J["ankle_r"]])
    feet[:, 1] = 0
    cos = np.sum(fwd * feet, axis=1) / (np.linalg.norm(fwd, axis=1) * np.linalg.norm(feet, axis=1))
    assert np.median(cos) > 0.7


@pytest.mark.parametrize("name", HDM05_TAKES)
def test_hdm05_take(hdm05, name):
    m, c = hdm05.get(name)
    assert m.n_frames >= 30 and m.rate == 120.0 and m.skeleton.n_joints == 31
    assert c.name == name and c.performer == name.split("_")[1] and c.n_frames == m.n_frames
    assert c.skeleton.names == COMMON_JOINTS
    foot = c.skeleton.foot
    assert 0.2 < foot.length < 0.32 and 0.05 < foot.ankle_height < 0.16
    _upright_first_frame(c)
    _left_is_left(c)
    err = mapped_position_errors(m, c, "hdm05").max(axis=0)
    for n in ("pelvis", "spine", "hip_l", "knee_l", "ankle_l", "toe_l", "hip_r", "knee_r", "ankle_r", "toe_r"):
        assert err[J[n]] < EXACT, n
    for n in ("chest", "neck", "clavicle_l", "clavicle_r", "shoulder_l", "elbow_r", "wrist_l", "wrist_r"):
        assert err[J[n]] < 0.01, n
    assert err[J["head"]] < 0.02


@pytest.mark.parametrize("name", BANDAI_TAKES)
def test_bandai_take(bandai, name):
    m, c = bandai.get(name)
    assert m.rate == 30.0 and m.skeleton.n_joints == 22 and c.performer == "bandai" and c.name == name
    foot = c.skeleton.foot
    assert 0.2 < foot.length < 0.32 and 0.05 < foot.ankle_height < 0.16
    _upright_first_frame(c)
    _left_is_left(c)
    assert mapped_position_errors(m, c, "bandai").max() < EXACT


@pytest.mark.parametrize("name", KICKS)
def test_kick_raises_the_left_foot_forward(hdm05, name):
    _, c = hdm05.get(name)
    p = c.positions()
    for j in ("ankle_l", "toe_l"):
        y = p[:, J[j], 1]
        assert y.max() - np.percentile(y, 5) > 0.8, j
    # The kick goes forward: at its peak the kicking ankle is ahead of the stance ankle
    # (by 0.12 to 1.1 m measured; two of bk's kicks go diagonally left-forward).
    k = int(np.argmax(p[:, J["ankle_l"], 1]))
    lateral = p[0, J["hip_l"]] - p[0, J["hip_r"]]
    fwd = np.cross(lateral, [0.0, 1.0, 0.0])
    assert np.dot(p[k, J["ankle_l"]] - p[k, J["ankle_r"]], fwd / np.linalg.norm(fwd)) > 0.1
    # ... and the right (stance) foot stays low.
    assert p[:, J["ankle_r"], 1].max() < 0.35


@pytest.mark.parametrize("name", SQUATS)
def test_squat_drops_the_root(hdm05, name):
    _, c = hdm05.get(name)
    y = c.root_positions[:, 1]
    assert y[:10].mean() - y.min() > 0.3


@pytest.mark.parametrize("name", STANDING)
def test_bandai_standing_feet_stay_put(bandai, name):
    _, c = bandai.get(name)
    p = c.positions()
    for j in ("ankle_l", "ankle_r", "toe_l", "toe_r"):
        assert np.ptp(p[:, J[j], 1]) < 0.05, j
    # The foot sites rest on the floor (y = 0).
    s = c.site_positions()
    names = [x.name for x in c.skeleton.sites]
    for n in ("heel_l", "ball_l", "toetip_l", "heel_r", "ball_r", "toetip_r"):
        assert abs(np.median(s[:, names.index(n), 1])) < 0.015, n


@pytest.mark.parametrize("which", ["hdm05", "bandai"])
def test_mirror_of_real_retargeted_takes(request, which):
    takes = request.getfixturevalue(which)
    name = (KICKS if which == "hdm05" else BANDAI_TAKES)[0]
    _, c = takes.get(name)
    mm = c.mirror()
    perm = c.skeleton.mirror_map()
    flip = np.array([-1.0, 1.0, 1.0])
    np.testing.assert_allclose(mm.positions(), c.positions()[:, perm] * flip, atol=1e-9)
    names = [s.name for s in c.skeleton.sites]
    sperm = [names.index(mirror_name(n, set(names))) for n in names]
    np.testing.assert_allclose(mm.site_positions(), c.site_positions()[:, sperm] * flip, atol=1e-9)
    # A mirrored left kick is a right kick.
    if which == "hdm05":
        p = mm.positions()
        assert np.ptp(p[:, J["ankle_r"], 1]) > 0.8 and p[:, J["ankle_l"], 1].max() < 0.35


@pytest.mark.parametrize("which", ["hdm05", "bandai"])
def test_feet_of_each_performer(request, which):
    """One foot model per performer; over all its takes' flat-foot frames (ankle and toe joint
    within 2 cm of their lowest) the heel, ball and toe tip sit on the floor."""
    takes = request.getfixturevalue(which)
    for performer in sorted({r.performer for r in takes.refs.values()}):
        names = [n for n, r in takes.refs.items() if r.performer == performer]
        heights = {k: [] for k in ("heel", "ball", "toetip")}
        for n in names:
            _, c = takes.get(n)
            assert c.skeleton.foot == takes.foot(performer).geometry
            p, sp = c.positions(), c.site_positions()
            sites = [x.name for x in c.skeleton.sites]
            for s in "lr":
                a, t = p[:, J["ankle_" + s], 1], p[:, J["toe_" + s], 1]
                flat = (a <= a.min() + 0.02) & (t <= t.min() + 0.02)
                for k in heights:
                    heights[k].append(sp[flat, sites.index(f"{k}_{s}"), 1])
        geo = takes.foot(performer).geometry
        assert 0.22 < geo.length < 0.3 and 0.06 < geo.ankle_height < 0.13, (performer, geo)
        for k, v in heights.items():
            assert abs(np.median(np.concatenate(v))) < 0.015, (performer, k)


def test_load_takes_bandai_pools_the_feet(bandai_dir):
    from footsee.io.loader import load_takes

    pooled = load_takes(bandai_dir, progress=False)
    own = load_takes(bandai_dir, progress=False, feet="take")
    assert [m.name for m in pooled] == [m.name for m in own] == sorted(BANDAI_TAKES)
    assert len({m.skeleton.foot for m in pooled}) == 1
    assert len({m.skeleton.foot for m in own}) > 1
    np.testing.assert_allclose(pooled[0].positions(), own[0].positions(), atol=1e-12)
