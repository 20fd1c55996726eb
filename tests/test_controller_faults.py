"""Sensor faults in the online loop: every fault a gap, timestamps honoured, the root's speed bounded, memory bounded.

Fast tests use the small procedural database of ``test_controller.py``; the slow ones inject
faults into the default data's sessions (``footsee.synth.sensor_faults``).
"""

from __future__ import annotations

import numpy as np
import pytest

from footsee import controller as C
from footsee.synth import sensor_faults as SF
from test_controller import MARCH, SPEC, _stream, db, model, take, walk  # noqa: F401  (fixtures)


def _starts(run):
    """Actions the avatar started (a followed start or switch)."""
    return [d for d in run.decisions if d.action in ("transition", "rule")]


def _fastest(run) -> float:
    m = run.motion(include_preroll=True)
    return float(np.max(np.linalg.norm(np.diff(m.root_positions, axis=0), axis=1)) * m.rate)


# ---------------------------------------------------------------------------------------
# faults are gaps
# ---------------------------------------------------------------------------------------
def test_every_fault_kind_is_a_logged_gap(db, model, take):
    frames = [np.array(f) for f in take.pressure.frames[:120]]
    kinds = {40: "zero", 41: "saturated", 60: "missing", 61: "non-finite", 80: "shape", 81: "dtype"}
    for n, kind in kinds.items():
        frames[n] = SF.bad_frame(kind, SPEC.shape)
    run, log = _stream(db, model, frames)
    assert [len(em) for n, _, em in log if n != "finish"] == [5] * len(frames)
    reason = {"zero": "dead", "saturated": "saturated", "missing": "missing", "non-finite": "non-finite",
              "shape": "shape", "dtype": "dtype"}
    assert [(g.pad_frame, g.reason) for g in run.gaps] == [(n, reason[k]) for n, k in sorted(kinds.items())]
    assert all(g.substitute == "last-vector" for g in run.gaps)
    assert all(np.isfinite(f.quats).all() and np.isfinite(f.root).all() for f in run.frames)
    assert C.run(db, model, frames).gaps == run.gaps     # batch == stream


def test_a_long_dead_pad_feeds_the_quiet_mean_then_starts_the_features_afresh(db, model, take):
    frames = [np.array(f) for f in take.pressure.frames[:200]]
    for n in range(50, 110):   # 5 s
        frames[n] = SF.bad_frame("zero", SPEC.shape)
    run = C.run(db, model, frames)
    subs = [g.substitute for g in run.gaps]
    hold = C.ControllerParams().fault_hold
    assert subs == ["last-vector"] * hold + ["quiet-mean"] * (60 - hold)
    assert not [d for d in _starts(run) if 50 <= d.event.frame < 110]      # nothing starts from the flood
    stream, _ = _stream(db, model, frames)
    np.testing.assert_array_equal(stream.frames.quats, run.frames.quats)  # the fresh feature start, both paths


def test_floods_start_no_action_and_suppressed_starts_are_logged(db, model, take):
    """A saturated flood in the middle of the march: no action starts from it."""
    march = next(s for s in take.segments if s.label == MARCH)
    frames, idx = SF.flood(take.pressure.frames, march.pad_start + 5, 3.0, "saturated")
    run = C.run(db, model, frames)
    assert all(g.reason == "saturated" for g in run.gaps) and len(run.gaps) == len(idx)
    assert not [d for d in _starts(run) if idx[0] <= d.event.frame <= idx[-1]]
    for d in run.decisions:
        if d.action == "suppressed":
            assert d.event.kind in ("start", "switch", "warp", "research")


def test_stuck_sensels_are_masked_and_logged_when_their_number_changes(db, model, take):
    frames, hit = SF.stick(take.pressure.frames[:300], 0.3, seed=1, sensels=6, seconds=5.0)
    run = C.run(db, model, frames)
    stuck = [g for g in run.gaps if g.reason == "stuck"]
    assert stuck and all(g.substitute == "masked" for g in stuck)
    assert stuck[0].pad_frame >= hit[0] + int(round(2.0 * SPEC.rate))   # after 2 s unchanged
    assert len(stuck) < 10                                              # on changes, not every frame


# ---------------------------------------------------------------------------------------
# timestamps
# ---------------------------------------------------------------------------------------
def test_a_hole_in_the_timestamps_is_missing_frames(db, model, take):
    frames = list(take.pressure.frames[:100])
    keep = [n for n in range(100) if not 40 <= n < 52]   # one second missing
    ts = [n / SPEC.rate + 3.0 for n in keep]             # any clock origin
    state = C.initial_state(db, model)
    out = []
    for n, t in zip(keep, ts):
        state, em = C.step(state, frames[n], t)
        out.append(em)
        assert len(em) == 5 * (13 if n == 52 else 1)     # the 12 missing slots emit their frames at once
    assert state.n == 100
    state, em = C.finish(state)
    out.append(em)
    run = C.run_from_state(state, out)
    assert [(g.pad_frame, g.reason) for g in run.gaps] == [(n, "missing") for n in range(40, 52)]
    assert [f.index for f in run.frames] == list(range(-55, 500))
    batch = C.run(db, model, [frames[n] for n in keep], timestamps=ts)
    assert batch.gaps == run.gaps
    np.testing.assert_array_equal(batch.frames.root, run.frames.root)
    # jitter within a quarter frame keeps the slots (the first timestamp fixes the clock)
    jitter = [t + 0.2 / SPEC.rate * (-1) ** k for k, t in enumerate(ts)]
    assert C.run(db, model, [frames[n] for n in keep], timestamps=jitter).gaps == run.gaps


def test_late_frames_are_dropped_and_clock_faults_logged(db, model, take):
    frames = list(take.pressure.frames[:40])
    ts = [n / SPEC.rate for n in range(40)]
    seq = frames[:20] + [frames[5]] + frames[20:]            # a frame arriving again, late
    tss = ts[:20] + [ts[5]] + ts[20:]
    tss[30] = float("nan")                                   # a broken timestamp: the frame takes the next slot
    tss[35:] = [t + 3600.0 for t in tss[35:]]                # a clock jump of an hour: not an hour of frames
    state = C.initial_state(db, model)
    outs = []
    for fr, t in zip(seq, tss):
        state, em = C.step(state, fr, t)
        outs.append(em)
    assert len(outs[20]) == 0 and outs[20].gaps[0].reason == "late"
    assert state.n == 40
    state, em = C.finish(state)
    run = C.run_from_state(state, outs + [em])
    assert [g.reason for g in run.gaps] == ["late", "timestamp", "timestamp"]
    assert len(run.frames) == 5 * (40 + 11)
    batch = C.run(db, model, seq, timestamps=tss)
    assert [(g.pad_frame, g.reason, g.detail) for g in batch.gaps] == [(g.pad_frame, g.reason, g.detail) for g in run.gaps]


# ---------------------------------------------------------------------------------------
# the root's speed
# ---------------------------------------------------------------------------------------
def test_the_root_never_moves_faster_than_max_root_speed(db, model, take, walk):
    """A rule motion that teleports by a metre: the output root follows at 3 m/s at most, then catches up."""
    root = np.array(walk.root_positions)
    root[40:, 0] += 1.0
    jumpy = walk.with_(root_positions=root, name="jumpy")
    rule = C.AssociationRule(MARCH, jumpy, loop=True)
    frames = take.pressure.frames
    free = C.run(db, model, frames, C.ControllerParams(rules=(rule,), max_root_speed=None))
    assert _fastest(free) > 30.0
    limited = C.run(db, model, frames, C.ControllerParams(rules=(rule,)))
    assert _fastest(limited) <= 3.0 + 1e-9
    lag = np.linalg.norm(limited.frames.root - free.frames.root, axis=1)
    assert lag.max() > 0.5 and lag[-50:].max() < 1e-9      # it lags behind the jump and catches up
    slow = C.run(db, model, frames, C.ControllerParams(rules=(rule,), max_root_speed=1.0))
    assert _fastest(slow) <= 1.0 + 1e-9


def test_garbage_input_keeps_the_root_physical(db, model, take):
    rng = np.random.default_rng(4)
    frames = [np.array(f) for f in take.pressure.frames[:300]]
    for n in rng.choice(300, 90, replace=False):
        frames[n] = SF.bad_frame(str(rng.choice(SF.KINDS)), SPEC.shape)
    for n in range(150, 170):
        frames[n] = rng.integers(0, 256, size=SPEC.shape).astype(np.uint8)   # noise: a flood
    run = C.run(db, model, frames, C.ControllerParams(fault_guard=False, fault_hold=None, bad_frame="repeat"))
    assert _fastest(run) <= 3.0 + 1e-9


# ---------------------------------------------------------------------------------------
# the default data
# ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def default_data():
    from footsee.pipeline import model_from_database
    from footsee.synth import sessions as S

    db, tests = S.load_default()
    return db, model_from_database(db), [t.takes[0] for t in tests[:2]]


def _measure(data, make):
    from footsee.evaluation import evaluate

    db, m, sessions = data
    runs = [C.run(db, m, make(t, k)) for k, t in enumerate(sessions)]
    ev = evaluate([(t.name, [d.event for d in r.decisions], t.segments) for t, r in zip(sessions, runs)],
                  params=m.params)
    return ev.rate, sum(len(_starts(r)) for r in runs), max(_fastest(r) for r in runs)


@pytest.mark.slow
def test_default_sessions_with_faults(default_data):
    """Two default test sessions (50 actions): 5 % zero or saturated frames start at most 3 more actions; floods none."""
    rate0, starts0, fast0 = _measure(default_data, lambda t, k: t.pressure.frames)
    for kind in ("zero", "saturated"):
        rate, starts, fast = _measure(default_data, lambda t, k: SF.spoil(t.pressure.frames, kind, 0.05, seed=k)[0])
        assert starts <= starts0 + 3, (kind, starts, starts0)
        assert abs(rate - rate0) <= 0.04, (kind, rate, rate0)
        assert fast <= 3.0 + 1e-9
    db, m, sessions = default_data
    for kind in ("zero", "saturated"):
        for k, t in enumerate(sessions):
            f = t.pressure.frames
            out, hit = list(f), set()
            for a, sec in ((len(f) // 4, 2.0), (len(f) // 2, 5.0)):
                g, idx = SF.flood(f, a + 7 * k, sec, kind)
                for i in idx:
                    out[i] = g[i]
                hit.update(idx.tolist())
            started = [d.event.frame for d in _starts(C.run(db, m, out))]
            assert not hit.intersection(started), (kind, t.name, sorted(hit.intersection(started)))


# ---------------------------------------------------------------------------------------
# bounded on a long run
# ---------------------------------------------------------------------------------------
@pytest.mark.slow
def test_memory_stays_put_on_a_long_faulty_stream(db, model, take):
    """4 minutes of pad frames with 5 % faults: Python's traced memory at 2 and at 4 minutes differ by < 0.33 MB.

    (0.33 MB per 2 minutes is the 10 MB per hour of the goal; ``benchmarks/bench_soak.py`` runs the hour.)
    """
    import tracemalloc

    state = C.initial_state(db, model)
    rec = C.Recorder(keep_frames=False, max_records=200)
    marks = {}
    tracemalloc.start()
    try:
        for n, fr in enumerate(SF.faulty_stream([take.pressure.frames], int(4 * 60 * SPEC.rate), 0.05), start=1):
            state, out = C.step(state, fr)
            rec.add(out)
            if n in (int(2 * 60 * SPEC.rate), int(4 * 60 * SPEC.rate)):
                marks[n] = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    a, b = sorted(marks)
    assert state.n == b and rec.n_frames == 5 * b
    assert sum(len(v) for v in rec.logs.values()) <= 4 * 200 and sum(rec.dropped.values()) > 0
    assert (marks[b] - marks[a]) / 2**20 < 0.33
