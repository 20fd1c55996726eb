"""Capture sessions: tiling segments, drawn quiet durations, both clocks, determinism."""

import numpy as np
import pytest

from footsee.database import covering_segments
from footsee.labels import QUIET, procedural_classes
from footsee.synth.sessions import RATIO, build_session, compose_procedural, default_database
from footsee.synth.subject import DATABASE_SUBJECT, TEST_SUBJECT

LABELS = ["kick/left/low", "step/right/left", "weight-transfer/-/down", "punch/right/high"]


@pytest.fixture(scope="module")
def small():
    return build_session("s", DATABASE_SUBJECT, LABELS, 30.0, seed=11)


def test_segments_tile_the_timeline(small):
    take = small.takes[0]
    T = take.motion.n_frames
    assert T % RATIO == 0
    assert covering_segments(take.segments, T)
    labels = [s.label for s in take.segments]
    assert [lab for lab in labels if lab != QUIET] == LABELS
    # quiet and actions alternate, starting and ending with quiet standing
    assert labels[0] == QUIET and labels[-1] == QUIET
    assert all((a == QUIET) != (b == QUIET) for a, b in zip(labels, labels[1:]))


def test_both_clocks_agree(small):
    take = small.takes[0]
    assert len(take.pressure) == take.motion.n_frames // RATIO
    np.testing.assert_allclose(take.pressure.timestamps, np.arange(len(take.pressure)) / 12.0)
    for s in take.segments:
        assert s.pad_start == s.start // RATIO
        assert s.pad_end == -(-s.end // RATIO)
        # the same instants on both clocks
        assert s.pad_start / 12.0 <= s.start / 60.0 < (s.pad_start + 1) / 12.0


def test_quiet_between_actions_has_the_drawn_durations():
    rng = np.random.default_rng(3)
    quiet = [2.0, 3.5, 1.75]
    c = compose_procedural(DATABASE_SUBJECT, ["kick/right/middle", "step/left/forward"], quiet, rng)
    # the quiet standing pieces hold exactly the drawn durations; the action
    # behaviours add their own short neutral lead-in/out, which is quiet too
    assert c.quiet_durations == tuple(quiet)
    segs = c.segments
    q = [s for s in segs if s.label == QUIET]
    for s, d in zip(q, quiet):
        assert (s.end - s.start) / 60.0 >= d - 1 / 60.0
    assert (q[0].end - q[0].start) / 60.0 == pytest.approx(quiet[0] + 0.0, abs=1.0)


def test_same_seed_byte_identical(tmp_path):
    a = build_session("s", TEST_SUBJECT, LABELS[:3], 20.0, seed=5)
    b = build_session("s", TEST_SUBJECT, LABELS[:3], 20.0, seed=5)
    pa, pb = a.save(tmp_path / "a.fsdb"), b.save(tmp_path / "b.fsdb")
    assert pa.read_bytes() == pb.read_bytes()
    c = build_session("s", TEST_SUBJECT, LABELS[:3], 20.0, seed=6)
    assert c.save(tmp_path / "c.fsdb").read_bytes() != pa.read_bytes()


def test_small_default_database_covers_repertoire():
    db = default_database(n_actions=25, seconds=80.0, n_takes=2)
    assert sorted(db.counts()) == sorted(procedural_classes())
    assert sum(db.counts().values()) == 25
    assert all(t.performer == DATABASE_SUBJECT.name for t in db)


def test_subject_mass_reaches_the_pad():
    """Doubling ``Subject.mass`` doubles the force the pad reads in quiet stance (within 2 %: level
    quantisation, the 1 kPa threshold at the footprint's edge and the additive noise do not scale)."""
    from dataclasses import replace

    from footsee.database import quiet_frames_mask

    light, heavy = (replace(DATABASE_SUBJECT, mass=m) for m in (55.0, 110.0))
    a, b = (build_session("s", s, LABELS[:1], 12.0, seed=3).takes[0] for s in (light, heavy))
    np.testing.assert_array_equal(a.motion.root_positions, b.motion.root_positions)  # same motion
    assert (a.get("body_mass"), b.get("body_mass")) == (55.0, 110.0)
    quiet = quiet_frames_mask(a)
    assert quiet.sum() > 60
    spec = a.pressure.spec

    def read(take):
        return spec.to_kpa(take.pressure.frames[quiet]).sum(axis=(1, 2)) * spec.sensel_area * 1000.0  # N

    ratio = read(b) / read(a)
    np.testing.assert_allclose(ratio, 2.0, rtol=0.02)
    # and the pad reads the body weight itself (within 5 %: the same effects, absolute)
    np.testing.assert_allclose(np.median(read(a)), 55.0 * 9.81, rtol=0.05)
