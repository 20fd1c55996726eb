"""The online controller (§5 timing, §6 editing): latency measured, never starving, rules, batch == stream.

The database is built here from the procedural behaviours (footsee.synth.behaviours) on the pad
simulator (footsee.synth.pad_model): one take with quiet standing, a left step forward, a march in
place (registered as ``march/-/-`` for the association rule) and a weight transfer. Sessions are
that take itself (the same performer: recognition is then reliable and the avatar must show the
user's own motion) or new behaviours.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from footsee import controller as C
from footsee.database import Database, Take
from footsee.editing.blend import EASE_MAX_SLOPE
from footsee.editing.contact import detect_contacts
from footsee.errors import ValidationError
from footsee.features import extract_features
from footsee.labels import QUIET, Segment, register_class
from footsee.motion import Motion, concatenate, slerp_rotations
from footsee.pressure import PadSpec
from footsee.recognition import RecognitionParams, build_model
from footsee.synth.behaviours import generate, quiet_standing
from footsee.synth.behaviours import step as behaviour_step
from footsee.synth.pad_model import PadPlacement, simulate_pad
from footsee.synth.subject import DATABASE_SUBJECT

MARCH = "march/-/-"
register_class(MARCH, "footwork", "test class: marching in place")
SPEC = PadSpec()


# ---------------------------------------------------------------------------------------
# a small procedural database
# ---------------------------------------------------------------------------------------
class _Part:
    def __init__(self, motion, onset, end):
        self.motion, self.onset, self.end = motion, onset, end


def _march(rng, subject=DATABASE_SUBJECT):
    """Marching in place: a 2 cm left step, then a 2 cm right step."""
    a = behaviour_step(subject, rng, "left", "forward", distance=0.02)
    b = behaviour_step(subject, rng, "right", "forward", distance=0.02)
    return _Part(concatenate([a.motion, b.motion]), a.onset, a.n_frames + b.end)


def _compose(name, parts, rng):
    """A take from (label, behaviour) parts: actions labelled [onset, end), the rest quiet."""
    motions, segs, n = [], [], 0
    for label, b in parts:
        m = b.motion
        if label == QUIET:
            segs.append((QUIET, n, n + m.n_frames))
        else:
            if b.onset > 0:
                segs.append((QUIET, n, n + b.onset))
            segs.append((label, n + b.onset, n + b.end))
            if b.end < m.n_frames:
                segs.append((QUIET, n + b.end, n + m.n_frames))
        motions.append(m)
        n += m.n_frames
    mot = concatenate(motions, name=name)
    T = (mot.n_frames // 5) * 5
    mot = mot[:T]
    segments = tuple(Segment.from_motion_frames(lab, s, min(e, T)) for lab, s, e in segs if s < T)
    sim = simulate_pad(mot, SPEC, placement=PadPlacement.identity(SPEC), rng=rng)
    return Take(name, mot, sim.pressure, segments, "database")


@pytest.fixture(scope="module")
def db():
    rng = np.random.default_rng(1)
    S = DATABASE_SUBJECT
    parts = [(QUIET, quiet_standing(S, rng, 3.0)),
             ("step/left/forward", generate("step/left/forward", S, rng)),
             (QUIET, quiet_standing(S, rng, 2.0)),
             (MARCH, _march(rng)),
             (QUIET, quiet_standing(S, rng, 2.0)),
             ("weight-transfer/-/left", generate("weight-transfer/-/left", S, rng)),
             (QUIET, quiet_standing(S, rng, 2.0))]
    return Database((_compose("db0", parts, rng),), "controller-test")


@pytest.fixture(scope="module")
def take(db):
    return db["db0"]


@pytest.fixture(scope="module")
def model(db):
    return C.model_from_database(db)


@pytest.fixture(scope="module")
def walk():
    """The mapped motion of the association rule: a distinct motion (steps forward, left then right)."""
    rng = np.random.default_rng(5)
    a = generate("step/left/forward", DATABASE_SUBJECT, rng)
    b = generate("step/right/forward", DATABASE_SUBJECT, rng)
    return concatenate([a.motion, b.motion], name="walk")


@pytest.fixture(scope="module")
def base_run(db, model, take):
    """The database take itself as the session, IK off (so played poses are the database's own)."""
    return C.run(db, model, take.pressure, C.ControllerParams(ik=False))


def _stream(db, model, frames, params=None):
    """Feed frames one by one on a simulated clock; returns (run, [(arrival, clock, frames)])."""
    state = C.initial_state(db, model, params)
    log, outs = [], []
    for n, fr in enumerate(frames):
        state, emitted = C.step(state, fr)
        log.append((n, (n + 1) / SPEC.rate, list(emitted)))  # pad frame n is available when it ends
        outs.append(emitted)
    state, emitted = C.finish(state)
    log.append(("finish", None, list(emitted)))
    outs.append(emitted)
    return C.run_from_state(state, outs), log


def _sample(motion: Motion, u: float) -> np.ndarray:
    return slerp_rotations(motion.rotations, np.array([u])).as_quat()[0]


def _same_rotation(qa, qb, tol=1e-9):
    return float(np.max((Rotation.from_quat(qa) * Rotation.from_quat(qb).inv()).magnitude())) <= tol


def _action_labels(run):
    return [d.event.label for d in run.decisions if d.event.kind in ("start", "switch")]


# ---------------------------------------------------------------------------------------
# latency, measured
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("k", [4, 10, 16])
def test_latency_is_fixed_measured_over_a_session(db, take, k):
    model = C.model_from_database(db, RecognitionParams().with_(look_ahead=k))
    frames = list(take.pressure.frames[:160])  # quiet, the step, quiet
    run, log = _stream(db, model, frames)
    per_arrival = [len(em) for n, _, em in log if n != "finish"]
    assert per_arrival == [5] * len(frames)  # every arrival emits one pad frame's worth, from the first on
    seen = []
    for n, clock, emitted in log:
        if n == "finish":
            continue
        pads = {f.pad_frame for f in emitted}
        assert len(pads) == 1
        i = pads.pop()
        assert n == i + k + 1                      # shown once pad frame i + k + 1 is available ...
        assert clock == pytest.approx((i + k + 2) / 12.0)  # ... i.e. (k + 2)/12 s after frame i began
        assert [f.index for f in emitted] == [5 * i + j for j in range(5)]
        for j, f in enumerate(emitted):
            assert f.emit_time == pytest.approx(clock)
            assert f.display_time == pytest.approx(clock + j / 60.0)
        seen.extend(f.index for f in emitted)
    seen.extend(f.index for f in log[-1][2])
    # pre-roll (k + 1 pad frames of the neutral pose), then every 60 Hz frame of the session, in order
    assert seen == list(range(-5 * (k + 1), 5 * len(frames)))
    assert all(f.mode == "hold" for f in run.frames if f.pad_frame < 0)
    # the effect of a decision: a start about frame i changes what frame 5i shows, emitted at arrival i+k+1
    starts = [d for d in run.decisions if d.event.kind in ("start", "switch")]
    assert starts, "the step should be recognized"
    ev = starts[0].event
    assert ev.decided_at == ev.frame + k
    arrival = next(n for n, _, em in log if n != "finish" and any(f.index == 5 * ev.frame for f in em))
    assert arrival == ev.frame + k + 1
    shown = next(f for f in run.frames if f.index == 5 * ev.frame)
    before = next(f for f in run.frames if f.index == 5 * ev.frame - 1)
    assert shown.mode in ("action", "rule") and before.mode == "idle"
    assert shown.take_frame == pytest.approx(5 * ev.take_frame)


def test_latency_constant_matches_paper(db, model):
    state = C.initial_state(db, model)
    assert state.look_ahead == 10
    assert state.latency == pytest.approx(1.0)  # 12 pad frames at 12 Hz


# ---------------------------------------------------------------------------------------
# never starving, bad frames logged
# ---------------------------------------------------------------------------------------
def _garbage_session(take):
    frames = [np.array(f) for f in take.pressure.frames[:200]]
    bad = {
        0: (None, "missing"),                                   # before any good frame
        1: (np.full((3, 3), 7, dtype=np.uint8), "shape"),
        30: (None, "missing"),
        31: (np.full(SPEC.shape, np.nan), "non-finite"),
        32: (np.full(SPEC.shape, 300.0), "out-of-range"),
        33: (-np.ones(SPEC.shape), "out-of-range"),
        34: (np.full(SPEC.shape, 2.5), "not-whole"),
        35: ("garbage", "shape"),
        36: (np.zeros(SPEC.shape, dtype=complex), "dtype"),
        60: (np.zeros((2,) + SPEC.shape, dtype=np.uint8), "shape"),
    }
    for n in range(70, 95):  # the pad goes silent for two seconds in the middle of the step
        bad[n] = (None, "missing")
    for n, (fr, _) in bad.items():
        frames[n] = fr
    return frames, {n: r for n, (_, r) in bad.items()}


@pytest.mark.parametrize("rparams", [None, RecognitionParams().with_(activity_threshold=1e-3, refractory_frames=0)],
                         ids=["default", "trigger-happy"])
def test_never_stops_emitting_and_logs_gaps(db, take, rparams):
    model = C.model_from_database(db, rparams) if rparams is not None else C.model_from_database(db)
    frames, bad = _garbage_session(take)
    run, log = _stream(db, model, frames)
    assert [len(em) for n, _, em in log if n != "finish"] == [5] * len(frames)
    idx = [f.index for f in run.frames]
    assert idx == list(range(-5 * 11, 5 * len(frames)))
    for f in run.frames:
        assert f.quats.shape == (21, 4) and np.all(np.isfinite(f.quats)) and np.all(np.isfinite(f.root))
        assert np.allclose(np.linalg.norm(f.quats, axis=1), 1.0)
    assert [(g.pad_frame, g.reason) for g in run.gaps] == sorted(bad.items())
    assert run.gaps[0].substitute == "quiet-mean"      # nothing good to repeat yet
    assert all(g.substitute == "last-good" for g in run.gaps[2:])
    # the output keeps moving through the silent stretch (playback or idle sway goes on)
    q = np.stack([f.quats for f in run.frames if 70 <= f.pad_frame < 95])
    assert np.max(np.abs(np.diff(q, axis=0))) > 0
    assert len(run.gap_table()) == len(bad)


def test_bad_frames_never_raise_quiet_policy(db, model, take):
    frames, bad = _garbage_session(take)
    run = C.run(db, model, frames, C.ControllerParams(bad_frame="quiet"))
    assert len(run.frames) == 5 * (len(frames) + 11)
    assert all(g.substitute == "quiet-mean" for g in run.gaps)
    assert [g.pad_frame for g in run.gaps] == sorted(bad)


def test_check_pad_frame_cases():
    good = np.zeros(SPEC.shape, dtype=np.uint8)
    assert C.check_pad_frame(good, SPEC)[0] is not None
    f, reason, _ = C.check_pad_frame(np.full(SPEC.shape, 3.0), SPEC)
    assert reason == "" and f.dtype == np.uint8 and int(f[0, 0]) == 3
    cases = [(None, "missing"), (np.zeros((64, 79)), "shape"), (np.full(SPEC.shape, np.inf), "non-finite"),
             (np.full(SPEC.shape, 256), "out-of-range"), (np.full(SPEC.shape, 0.5), "not-whole"),
             (np.zeros(SPEC.shape, dtype=bool), "dtype")]
    for frame, want in cases:
        assert C.check_pad_frame(frame, SPEC)[:2] == (None, want)
    low = PadSpec(levels=100)
    assert C.check_pad_frame(np.full(low.shape, 101, dtype=np.uint8), low)[1] == "out-of-range"


# ---------------------------------------------------------------------------------------
# streaming == batch
# ---------------------------------------------------------------------------------------
def test_streaming_equals_batch(db, model, take):
    frames, _ = _garbage_session(take)
    params = C.ControllerParams()
    batch = C.run(db, model, frames, params)
    stream, _ = _stream(db, model, frames, params)
    assert len(batch.frames) == len(stream.frames)
    for a, b in zip(batch.frames, stream.frames):
        assert (a.index, a.pad_frame, a.source, a.take, a.mode, a.label) == \
               (b.index, b.pad_frame, b.source, b.take, b.mode, b.label)
        assert a.take_frame == b.take_frame and a.emit_time == b.emit_time and a.transition == b.transition
        np.testing.assert_array_equal(a.quats, b.quats)
        np.testing.assert_array_equal(a.root, b.root)
    assert batch.decisions == stream.decisions
    assert batch.gaps == stream.gaps
    assert batch.transitions == stream.transitions
    assert batch.step_fixes == stream.step_fixes
    np.testing.assert_array_equal(batch.pad_offset, stream.pad_offset)


def test_step_is_pure(db, model, take):
    s0 = C.initial_state(db, model)
    s1, out1 = C.step(s0, take.pressure.frames[0])
    s1b, out1b = C.step(s0, take.pressure.frames[0])
    assert s0.n == 0 and s1.n == 1
    for a, b in zip(out1, out1b):
        np.testing.assert_array_equal(a.quats, b.quats)
    with pytest.raises(ValueError):
        s1.avatar.pose.last_q[0, 0] = 2.0  # state arrays are read-only
    with pytest.raises(ValueError):
        out1.frames.quats[0, 0, 0] = 2.0   # and so are the frames handed out


# ---------------------------------------------------------------------------------------
# what plays
# ---------------------------------------------------------------------------------------
def test_recognized_action_plays_database_motion(take, base_run):
    run = base_run
    labels = _action_labels(run)
    assert "weight-transfer/-/left" in labels and MARCH in labels
    act = [f for f in run.session_frames() if f.mode == "action"]
    assert len(act) > 300
    settled = [f for f in act if f.transition == 0.0]
    assert len(settled) > 0.8 * len(act)
    for f in settled:  # after the transition, the output pose is the database take's frame
        assert f.take == "db0"
        assert _same_rotation(f.quats, _sample(take.motion, f.take_frame))
    # the session is the database take, so where the right action was recognized the avatar shows the
    # user's own motion in sync: the frame shown for output index m is (about) the user's motion frame m
    truth = {m: s.label for s in take.segments if not s.is_quiet for m in range(s.start, s.end)}
    right = [f for f in settled if truth.get(f.index) == f.label]
    assert len(right) > 0.5 * len(settled)
    lag = np.array([f.take_frame - f.index for f in right])
    assert np.mean(np.abs(lag) <= 1.0) > 0.9
    # and the start lands where the recognizer said: database motion frame 5 * take_frame
    for d in run.decisions:
        if d.event.kind in ("start", "switch") and d.action == "transition":
            f = next(f for f in run.frames if f.index == d.output_index)
            assert f.take_frame == pytest.approx(5 * d.event.take_frame)
            assert f.transition == 1.0


def test_association_rule_plays_mapped_motion(db, model, take, walk):
    rule = C.AssociationRule(MARCH, walk, loop=True)
    params = C.ControllerParams(rules=(rule,), contacts=False, ik=False)
    march = next(s for s in take.segments if s.label == MARCH)
    frames = take.pressure.frames[:march.pad_end + 20]
    run = C.run(db, model, frames, params)
    plain = C.run(db, model, frames, params.with_(rules=()))
    march_starts = [d for d in run.decisions if d.event.label == MARCH and d.event.kind in ("start", "switch")]
    assert march_starts and all(d.action == "rule" for d in march_starts)
    ruled = [f for f in run.session_frames() if f.mode == "rule"]
    assert len(ruled) > 100
    settled = [f for f in ruled if f.transition == 0.0]
    assert settled
    for f in settled:
        assert f.take == "walk" and f.label == MARCH
        assert _same_rotation(f.quats, _sample(walk, f.take_frame))
    # the planar root follows the walk's own steps (relative root accumulated)
    by_index = {f.index: f for f in run.frames}
    P = walk.root_positions[:, [0, 2]]
    checked = 0
    for f in settled:
        g = by_index.get(f.index - 1)
        if g is None or g.mode != "rule" or g.transition != 0.0:
            continue
        want = np.interp(f.take_frame, np.arange(len(P)), P[:, 0]) - np.interp(g.take_frame, np.arange(len(P)), P[:, 0])
        assert f.root[0] - g.root[0] == pytest.approx(want, abs=1e-12)
        checked += 1
    assert checked > 50
    # without the rule, the same frames play the database's march
    plain_modes = {f.index: (f.mode, f.take) for f in plain.session_frames()}
    assert all(plain_modes[f.index] == ("action", "db0") for f in settled if plain_modes[f.index][0] != "idle")
    assert any(plain_modes[f.index] == ("action", "db0") for f in settled)


def test_idle_loops_quiet_standing_and_sways(db, model, take):
    quiet = [s for s in take.segments if s.is_quiet]
    longest = max(quiet, key=lambda s: s.end - s.start)
    frames = list(take.pressure.frames[:30]) * 4  # quiet standing only (the first 2.5 s, four times)
    run = C.run(db, model, frames)
    sess = run.session_frames()
    assert all(f.mode == "idle" and f.source == "idle" and f.label == QUIET for f in sess)
    tf = np.array([f.take_frame for f in sess])
    assert tf.min() >= longest.start and tf.max() <= longest.end - 1
    assert np.sum(np.diff(tf) < 0) >= 2      # it loops
    q = np.stack([f.quats for f in sess])
    assert np.ptp(q, axis=0).max() > 1e-3    # and sways: the pose is not frozen
    assert len(run.transitions) >= 2 and all(t.to_source == "idle" for t in run.transitions)


def test_transitions_have_no_jump_above_bound(db, model, take):
    """Bound per joint and 60 Hz frame: (playback speed) x (largest database step) + EASE_MAX_SLOPE |D| / L.

    Displacement mapping changes a joint per frame by at most the source's own change (times the
    playback speed, measured from the frames' take positions) plus ``1.5 |D_j| / L`` (smoothstep).
    The session is an aborted march: the user stops mid-step, so the avatar must leave a lifted-leg
    pose (|D| > 17 deg); with hard cuts (``transition_time = 0``) the output jumps by about |D|.
    """
    march = next(s for s in take.segments if s.label == MARCH)
    frames = list(take.pressure.frames[march.pad_start - 20:march.pad_start + 25]) + list(take.pressure.frames[:40])
    P = C.ControllerParams()
    run = C.run(db, model, frames, P)
    L = round(P.transition_time * 60)
    src = take.motion.rotations
    db_step = float(np.max((src[1:] * src[:-1].inv()).magnitude()))
    sess = run.session_frames()
    speed = max(abs(b.take_frame - a.take_frame) for a, b in zip(sess, sess[1:])
                if a.take == b.take and b.transition < 1.0)
    big = max(t.max_angle for t in run.transitions)
    bound = speed * db_step + EASE_MAX_SLOPE[P.ease] * big / L + 1e-9

    def max_jump(r):
        m = r.motion()
        return float(np.max((m.rotations[1:] * m.rotations[:-1].inv()).magnitude()))

    assert big > np.radians(17.0)
    fastest = model.params.warp_max * max((1.0, *model.params.tempo_variants))  # rates in the recorded clock
    assert speed <= fastest + P.realign_jump / P.realign_frames
    assert max_jump(run) <= bound
    assert np.degrees(bound) < 12.0                # the bound, in degrees per 60 Hz frame
    cut = C.run(db, model, frames, P.with_(transition_time=0.0))
    assert max_jump(cut) > bound


def test_contacts_kept_through_idle_loop_wraps(db, model, take):
    frames = list(take.pressure.frames[:30]) * 4
    on = C.run(db, model, frames, C.ControllerParams(ik=False))
    off = C.run(db, model, frames, C.ControllerParams(ik=False, contacts=False))

    def wrap_slide(run):
        m = run.motion()
        pos = m.positions()
        sk = m.skeleton
        out = []
        for t in run.transitions:
            a, b = t.output_index - 1, t.output_index + 15
            for side in ("left", "right"):
                xz = pos[a:b, sk.role("ankle", side)][:, [0, 2]]
                out.append(np.linalg.norm(xz - xz[0], axis=1).max())
        return max(out)

    assert wrap_slide(on) < 1e-3           # both feet planted: their planar positions are held
    assert wrap_slide(off) > wrap_slide(on)


@pytest.fixture(scope="module")
def step_db():
    """A database whose only action is a short (12 cm) step, for the IK test (no confusion possible)."""
    rng = np.random.default_rng(2)
    S = DATABASE_SUBJECT
    parts = [(QUIET, quiet_standing(S, rng, 3.0)),
             ("step/left/forward", generate("step/left/forward", S, rng, distance=0.12)),
             (QUIET, quiet_standing(S, rng, 3.0))]
    return Database((_compose("short", parts, rng),), "ik-test")


def test_step_landing_corrected_with_ik(step_db):
    """The user steps 25 cm, the database's step is 12 cm: the IK moves the avatar's landing to the user's."""
    model = C.model_from_database(step_db)
    rng = np.random.default_rng(3)
    S = DATABASE_SUBJECT
    user_step = generate("step/left/forward", S, rng, distance=0.25)
    parts = [(QUIET, quiet_standing(S, rng, 2.5)), ("step/left/forward", user_step),
             (QUIET, quiet_standing(S, rng, 2.5))]
    session = _compose("session", parts, rng)
    fs = extract_features(session.pressure)
    seg = next(s for s in session.segments if not s.is_quiet)
    home = fs.ankle[seg.pad_start - 2, 0]
    # pad frames where the user's left foot is planted forward, and the quiet standing after the step
    forward = [i for i in range(seg.pad_start, seg.pad_end) if fs.ankle_valid[i, 0] and fs.ankle[i, 0, 1] > home[1] + 0.2]
    after = list(range(seg.pad_end + 5, len(fs)))
    assert len(forward) >= 3
    res = {}
    for ik in (True, False):
        run = C.run(step_db, model, session.pressure, C.ControllerParams(ik=ik))
        assert _action_labels(run)[:1] == ["step/left/forward"]
        drift = run.ankle_drift(fs)
        res[ik] = (np.nanmedian(drift[forward, 0]), np.nanmean(drift[after]), run)
    (fwd_ik, after_ik, run_ik), (fwd_no, after_no, _) = res[True], res[False]
    fix = run_ik.step_fixes[0]
    assert fix.foot == "left" and 0.08 < fix.c_z < 0.18   # moved forward by about 25 - 12 cm
    assert fwd_no > 0.08                                   # without IK the avatar's foot lands short ...
    assert fwd_ik < 0.025                                  # ... with IK within 2 sensels of the user's
    assert after_ik < 0.025 and after_no < 0.025           # back home: the correction is let go at the return swing


def test_idle_recentres_on_the_users_feet(db, model, take, base_run):
    """A pad offset 6 cm off: while idle with both feet in full contact the avatar moves onto the user."""
    true = base_run.pad_offset                      # per foot, calibrated at the first two-foot frame
    wrong = (float(true[:, 0].mean()), float(true[:, 1].mean()) + 0.06)
    frames = list(take.pressure.frames[:30]) * 3    # quiet standing
    fs = extract_features(np.stack(frames))
    res = {}
    for ik in (True, False):
        run = C.run(db, model, frames, C.ControllerParams(ik=ik, pad_offset=wrong))
        np.testing.assert_allclose(run.pad_offset, [wrong, wrong])
        m = run.motion()
        pos = m.positions()
        mid = pos[:, [m.skeleton.role("ankle", "left"), m.skeleton.role("ankle", "right")]][:, :, [0, 2]].mean(axis=1)
        user = (fs.ankle[:, :, :] + np.asarray(wrong)).mean(axis=1)  # (T, 2)
        last = slice(len(frames) - 10, len(frames))
        res[ik] = (np.linalg.norm(mid[5 * np.arange(len(frames))[last] + 2] - user[last], axis=1).mean(),
                   float(np.max(np.linalg.norm(np.diff(m.root_positions[:, [0, 2]], axis=0), axis=1))))
    (d_ik, speed_ik), (d_no, _) = res[True], res[False]
    assert d_no > 0.05                               # left alone, the avatar stays 6 cm away
    assert d_ik < 0.025                              # re-centred to within the IK threshold
    assert speed_ik < 0.004                          # smoothly: under 4 mm per 60 Hz frame


# ---------------------------------------------------------------------------------------
# parameters, records, helpers
# ---------------------------------------------------------------------------------------
def test_params_and_rules_validate(walk):
    with pytest.raises(ValidationError):
        C.ControllerParams(transition_time=-1)
    with pytest.raises(ValidationError):
        C.ControllerParams(bad_frame="skip")
    with pytest.raises(ValidationError):
        C.ControllerParams(pad_offset=(0.0, np.nan))
    with pytest.raises(ValidationError):
        C.AssociationRule("not a key", walk)
    r = C.AssociationRule(MARCH, walk)
    with pytest.raises(ValidationError):
        C.ControllerParams(rules=(r, r))


def test_model_from_database_is_build_model_on_features(db, model):
    lf = C.database_features(db)
    assert [t.take_id for t in lf] == ["db0"]
    np.testing.assert_array_equal(lf[0].features, extract_features(db["db0"].pressure).vector)
    ref = build_model(lf)
    np.testing.assert_array_equal(ref.quiet.mean, model.quiet.mean)
    assert [t.label for t in ref.templates] == [t.label for t in model.templates]


def test_run_tables_and_motion(base_run, take):
    m = base_run.motion()
    assert m.n_frames == 5 * len(take.pressure) and m.rate == 60.0
    assert base_run.motion(include_preroll=True).n_frames == m.n_frames + 55
    dt = base_run.decision_table()
    assert len(dt) == len(base_run.decisions)
    assert np.all(dt.decided_at == dt.frame + 10)
    assert np.allclose(dt.emit_time, (dt.frame + 12) / 12.0)
    ft = base_run.frame_table()
    assert set(ft["mode"]) <= set(C.MODES)
    c = detect_contacts(m)
    assert c.shape == (m.n_frames, 2)


def test_cli_recognize_writes_bvh_and_log(tmp_path, db, take):
    import pandas as pd

    from footsee.cli import main
    from footsee.cli.recognize import load_recording
    from footsee.io.bvh import read_bvh
    from footsee.io.padfile import save_pad_recording

    db_path = db.save(tmp_path / "db.fsdb")
    rec = save_pad_recording(take.pressure[:80], tmp_path / "session.npz")
    out, log = tmp_path / "avatar.bvh", tmp_path / "decisions.csv"
    assert main(["recognize", "--db", str(db_path), str(rec), "--out", str(out), "--log", str(log)]) == 0
    back = read_bvh(out)
    assert back.n_frames == 5 * 80 and back.rate == pytest.approx(60.0)
    table = pd.read_csv(log)
    assert list(table.columns[:4]) == ["frame", "decided_at", "kind", "label"]
    # a database as the recording: its first take's pressure, with its labelled segments
    pressure, segments = load_recording(db_path)
    np.testing.assert_array_equal(pressure.frames, take.pressure.frames)
    assert segments == take.segments


def test_decisions_are_the_recognizers_own(db, model, take):
    """The controller feeds the recognizer exactly the features of the pad frames (+ its end-of-stream rule)."""
    from footsee.recognition import recognize

    frames = take.pressure.frames[:150]
    run = C.run(db, model, frames)
    want = recognize(model, extract_features(frames).vector)
    assert [d.event for d in run.decisions] == want
    # tempo variants (on by default) are told as the recorded takes the controller plays
    assert model.params.tempo_variants and any(e.take_id for e in want)
    assert all(e.take_id is None or e.take_id in {t.name for t in db.takes} for e in want)


def test_accepts_a_pipeline_model_with_normalization(db, take):
    """A footsee.pipeline.FootSeeModel brings its feature and normalization settings along."""
    from footsee import pipeline
    from footsee.recognition import recognize

    bundle = pipeline.model_from_database(db)
    frames = take.pressure.frames[:150]
    run = C.run(db, bundle, frames)
    want = recognize(bundle.recognition, bundle.vectors(extract_features(frames, params=bundle.features)))
    assert [d.event for d in run.decisions] == want


def test_cli_evaluate_tempo_variants_and_a_bad_rate(tmp_path, db, take, capsys):
    import json

    from footsee.cli import main
    from footsee.database import Database

    db_path = db.save(tmp_path / "db.fsdb")
    s_path = Database((take,), name="s").save(tmp_path / "s.fsdb")
    out = tmp_path / "e.json"
    assert main(["evaluate", "--db", str(db_path), "--sessions", str(s_path), "--tempo-variants", "--json",
                 str(out), "--label-neighbours", "2", "--look-back", "4"]) == 0
    p = json.loads(out.read_text())["params"]
    assert p["tempo_variants"] == [] and p["label_neighbours"] == 2 and p["look_back"] == 4
    capsys.readouterr()
    assert main(["evaluate", "--db", str(db_path), "--sessions", str(s_path), "--tempo-variants", "0.8", "1"]) == 2
    err = capsys.readouterr().err
    assert "tempo_variants" in err and "Traceback" not in err
