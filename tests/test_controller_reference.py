"""The restructured controller against the frozen first one (tests/reference/controller_v0.py).

On input without sensor faults the two must give the same frames (allclose 1e-9: quaternions,
roots, take frames, transition weights), the same frame metadata, and identical decisions, gaps,
transitions and step fixes (floats of the records to 1e-9). With the fault rules off
(``faults=None``) and no root speed limit the new one must also handle the first one's bad frames
(missing, wrong shape, NaN, out of range) identically. Random streams (hypothesis) cut, repeat and
spoil the database take's frames and draw the editing settings.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from footsee import controller as C
from reference import controller_v0 as R
from test_controller import MARCH, _garbage_session, db, model, step_db, take, walk  # noqa: F401  (fixtures)

PLAIN = {"faults": None, "max_root_speed": None}   # the first controller's input handling, no speed limit


def _params(module, **kw):
    """The same settings for both controllers (the new one's own fields only where it has them)."""
    own = {k: kw.pop(k) for k in list(kw) if k in ("faults", "max_root_speed")}
    if module is R:
        return R.ControllerParams(**kw)
    return C.ControllerParams(**kw, **own)


def _close(a: float, b: float) -> bool:
    return abs(float(a) - float(b)) <= 1e-9 * max(1.0, abs(float(a)))


def assert_same_run(ref, new):
    fr, fn = list(ref.frames), list(new.frames)
    assert len(fr) == len(fn)
    np.testing.assert_allclose(np.stack([f.quats for f in fn]), np.stack([f.quats for f in fr]), atol=1e-9, rtol=0)
    np.testing.assert_allclose(np.stack([f.root for f in fn]), np.stack([f.root for f in fr]), atol=1e-9, rtol=0)
    for a, b in zip(fr, fn):
        assert (a.index, a.pad_frame, a.source, a.take, a.mode, a.label) == \
               (b.index, b.pad_frame, b.source, b.take, b.mode, b.label)
        assert (a.take_frame is None) == (b.take_frame is None)
        assert a.take_frame is None or _close(a.take_frame, b.take_frame)
        assert _close(a.transition, b.transition)
        assert a.emit_time == b.emit_time and a.display_time == b.display_time
    assert [(d.event, d.action, d.output_index) for d in ref.decisions] == \
           [(d.event, d.action, d.output_index) for d in new.decisions]
    assert [(g.pad_frame, g.reason, g.detail, g.substitute) for g in ref.gaps] == \
           [(g.pad_frame, g.reason, g.detail, g.substitute) for g in new.gaps]
    assert len(ref.transitions) == len(new.transitions)
    for a, b in zip(ref.transitions, new.transitions):
        assert (a.output_index, a.pad_frame, a.from_source, a.to_source, a.length) == \
               (b.output_index, b.pad_frame, b.from_source, b.to_source, b.length)
        assert _close(a.max_angle, b.max_angle)
    assert len(ref.step_fixes) == len(new.step_fixes)
    for a, b in zip(ref.step_fixes, new.step_fixes):
        assert (a.pad_frame, a.user_frame, a.foot, a.take_frame) == (b.pad_frame, b.user_frame, b.foot, b.take_frame)
        for f in ("c_x", "c_z", "applied_x", "applied_z"):
            assert _close(getattr(a, f), getattr(b, f))
    if ref.pad_offset is None:
        assert new.pad_offset is None
    else:
        np.testing.assert_allclose(new.pad_offset, ref.pad_offset, atol=1e-9, rtol=0)
    assert ref.n_pad_frames == new.n_pad_frames


def both(db, model, frames, **kw):
    return R.run(db, model, frames, _params(R, **dict(kw))), C.run(db, model, frames, _params(C, **dict(kw)))


def test_the_database_take_itself(db, model, take):
    ref, new = both(db, model, take.pressure)
    assert len(ref.decisions) >= 3 and len(ref.transitions) >= 3
    assert_same_run(ref, new)


def test_the_first_controllers_bad_frames(db, model, take):
    frames, _ = _garbage_session(take)
    assert_same_run(*both(db, model, frames, **PLAIN))
    assert_same_run(*both(db, model, frames, bad_frame="quiet", **PLAIN))


def test_association_rule_and_no_contacts(db, model, take, walk):
    rule_r = R.AssociationRule(MARCH, walk, loop=True)
    rule_c = C.AssociationRule(MARCH, walk, loop=True)
    frames = take.pressure.frames[:260]
    ref = R.run(db, model, frames, R.ControllerParams(rules=(rule_r,), contacts=False))
    new = C.run(db, model, frames, C.ControllerParams(rules=(rule_c,), contacts=False))
    assert any(d.action == "rule" for d in ref.decisions)
    assert_same_run(ref, new)


def test_step_landings_corrected_alike(step_db):
    from test_controller import _compose
    from footsee.labels import QUIET
    from footsee.synth.behaviours import generate, quiet_standing
    from footsee.synth.subject import DATABASE_SUBJECT

    rng = np.random.default_rng(3)
    S = DATABASE_SUBJECT
    parts = [(QUIET, quiet_standing(S, rng, 2.5)), ("step/left/forward", generate("step/left/forward", S, rng, distance=0.25)),
             (QUIET, quiet_standing(S, rng, 2.5))]
    session = _compose("session", parts, rng)
    model = C.model_from_database(step_db)
    ref, new = both(step_db, model, session.pressure)
    assert ref.step_fixes
    assert_same_run(ref, new)


def test_streaming_new_equals_the_reference_streaming(db, model, take):
    frames = list(take.pressure.frames[:120])
    sr = R.initial_state(db, model)
    sn = C.initial_state(db, model)
    for fr in frames:
        sr, er = R.step(sr, fr)
        sn, en = C.step(sn, fr)
        en = list(en)
        assert len(er) == len(en) == 5
        for a, b in zip(er, en):
            assert a.index == b.index and a.mode == b.mode
            np.testing.assert_allclose(b.quats, a.quats, atol=1e-9, rtol=0)
            np.testing.assert_allclose(b.root, a.root, atol=1e-9, rtol=0)


@st.composite
def streams(draw):
    """A stream cut from the database take: pieces in any order, some repeated, some frames spoiled."""
    n_pieces = draw(st.integers(1, 3))
    pieces = [(draw(st.integers(0, 350)), draw(st.integers(10, 45))) for _ in range(n_pieces)]
    spoil = draw(st.lists(st.tuples(st.integers(0, 200), st.sampled_from(["none", "nan", "shape", "high"])),
                          max_size=6))
    kw = {"transition_time": draw(st.sampled_from([0.0, 0.1, 0.25])), "contacts": draw(st.booleans()),
          "ik": draw(st.booleans()), "realign_jump": draw(st.sampled_from([3.0, 15.0])),
          "ease": draw(st.sampled_from(["smoothstep", "cosine"])), "bad_frame": draw(st.sampled_from(["repeat", "quiet"]))}
    return pieces, spoil, kw


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(streams())
def test_random_streams_match_the_reference(db, model, take, case):
    """Spoiled streams with the first controller's input handling; their clean frames with the default rules.

    Cut streams make the user jump from one place to another, so the first
    controller's root may move faster than 3 m/s: the new one's root is then
    the first one's with each step clamped (:func:`footsee.controller.render.limit_steps`).
    """
    from footsee.controller.render import limit_steps

    pieces, spoil, kw = case
    src = take.pressure.frames
    frames = [np.array(f) for a, n in pieces for f in src[a:a + n]]
    bad = {"none": None, "nan": np.full(src.shape[1:], np.nan), "shape": np.zeros((3, 4), dtype=np.uint8),
           "high": np.full(src.shape[1:], 400.0)}
    for at, what in spoil:
        if at < len(frames):
            frames[at] = bad[what]
    assert_same_run(*both(db, model, frames, **PLAIN, **kw))
    clean = [f for f in frames if isinstance(f, np.ndarray) and f.shape == src.shape[1:] and f.dtype == np.uint8]
    ref, new = both(db, model, clean, **kw)      # the default fault rules see nothing wrong in these frames
    roots = np.stack([f.root for f in ref.frames])
    np.testing.assert_allclose(new.frames.root, limit_steps(roots[0], roots, 3.0 / 60.0), atol=1e-9, rtol=0)
    assert_same_run(ref, both(db, model, clean, max_root_speed=None, **kw)[1])


@pytest.mark.slow
def test_the_default_benchmark_session():
    """The first minute of the benchmark's session (the database performer) on the default database."""
    from footsee.pipeline import model_from_database
    from footsee.synth import sessions as S
    from footsee.synth.subject import DATABASE_SUBJECT

    db, _ = S.load_default()
    sess = S.build_session("same-performer", DATABASE_SUBJECT, *_bench_labels(), 4242)
    m = model_from_database(db)
    frames = sess.takes[0].pressure.frames[:720]
    ref, new = R.run(db, m, frames), C.run(db, m, frames)
    assert sum(d.event.kind in ("start", "switch") for d in ref.decisions) >= 5 and ref.step_fixes
    assert_same_run(ref, new)


def _bench_labels():
    """The labels and length of ``benchmarks/bench_controller.py``'s session (every class once, shuffled, 120 s)."""
    from footsee.labels import procedural_classes

    rng = np.random.default_rng(2003)
    classes = procedural_classes()
    labels = [classes[i] for i in rng.permutation(len(classes))]
    n = max(1, int(round(len(labels) * min(1.0, 120.0 / 165.0))))
    return labels[:n], 120.0
