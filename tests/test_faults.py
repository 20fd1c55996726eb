"""Sensor faults (footsee.faults): each kind by a known case, the dead-pad rule's cases, stuck sensels, batch == stream.

Frames are hand-made: two rectangular "feet" of 24 x 6 sensels whose levels scale with the load
(the pad's calibration is linear, so the sum of levels is proportional to the force).
"""

from __future__ import annotations

import numpy as np
import pytest

from footsee import faults as FL
from footsee.errors import ValidationError
from footsee.pressure import PadSpec

SPEC = PadSpec()
RATE = SPEC.rate


def feet(load=1.0, rows=(20, 44), left=(30, 36), right=(44, 50), level=40, only=None):
    """Two feet standing (or ``only`` one of them); ``load`` scales the levels (1 = standing weight)."""
    f = np.zeros(SPEC.shape, dtype=np.uint8)
    v = int(np.clip(round(level * load), 1, 254))
    for side, cols in (("left", left), ("right", right)):
        if only in (None, side):
            f[rows[0]:rows[1], cols[0]:cols[1]] = v
    return f


def _noisy(frame, rng):
    """Sensor noise of one level on the loaded sensels (a real pad's readings never hold still)."""
    out = frame.astype(int) + (frame > 0) * rng.integers(-1, 2, size=frame.shape)
    return np.clip(out, 0, 255).astype(np.uint8)


def stand(n, rng, **kw):
    return [_noisy(feet(**kw), rng) for _ in range(n)]


def kinds(frames, params=None):
    return [v.kind for v in FL.classify(frames, SPEC, params)]


ZERO = np.zeros(SPEC.shape, dtype=np.uint8)


# ---------------------------------------------------------------------------------------
# structural kinds and floods
# ---------------------------------------------------------------------------------------
def test_structural_kinds():
    cases = [(None, "missing"), (np.zeros((64, 79)), "shape"), ("garbage", "shape"),
             (np.zeros(SPEC.shape, dtype=complex), "dtype"), (np.zeros(SPEC.shape, dtype=bool), "dtype"),
             (np.full(SPEC.shape, np.nan), "non-finite"), (np.full(SPEC.shape, 300.0), "out-of-range"),
             (-np.ones(SPEC.shape), "out-of-range"), (np.full(SPEC.shape, 2.5), "not-whole")]
    state = FL.initial_state(SPEC)
    for frame, want in cases:
        new, v = FL.step(state, frame)
        assert (v.kind, v.frame) == (want, None) and v.fault and v.detail
        assert new is state                      # a fault does not change the context
    v = FL.step(state, feet().astype(float))[1]  # whole float levels are accepted, as uint8
    assert v.kind == "valid" and v.frame.dtype == np.uint8 and not v.fault
    assert FL.check_frame(np.full(PadSpec(levels=100).shape, 101, dtype=np.uint8), PadSpec(levels=100))[1] == "out-of-range"


def test_saturated_floods():
    rng = np.random.default_rng(0)
    before = stand(5, rng)
    full = np.full(SPEC.shape, 255, dtype=np.uint8)
    row = feet()
    row[10] = 255                                 # a shorted row: 80 sensels at the top level
    noise = rng.integers(1, 60, size=SPEC.shape).astype(np.uint8)  # every sensel loaded, none saturated
    few = feet()
    few[30, 31:33] = 255                          # two saturated sensels under a heel: normal
    assert kinds(before + [full, row, noise, few]) == ["valid"] * 5 + ["saturated"] * 3 + ["valid"]


# ---------------------------------------------------------------------------------------
# the dead-pad rule, case by case
# ---------------------------------------------------------------------------------------
def test_empty_pad_before_anyone_stood_on_it_is_valid():
    assert kinds([ZERO] * 30) == ["valid"] * 30


def test_pad_dies_under_a_standing_user():
    """Rule 4: full load away from the edges, then nothing: dead until load returns."""
    rng = np.random.default_rng(1)
    got = kinds(stand(24, rng) + [ZERO] * 30 + stand(3, rng))
    assert got == ["valid"] * 24 + ["dead"] * 30 + ["valid"] * 3


def test_pad_dies_under_one_foot():
    """A kick's stance: the whole weight on one foot is still the user's weight."""
    rng = np.random.default_rng(2)
    frames = stand(24, rng) + stand(6, rng, only="left", load=2.0) + [ZERO] * 4
    assert kinds(frames)[-4:] == ["dead"] * 4


def test_hop_after_a_push_off_is_a_flight():
    """Rule 3: a loading push-off (1.6 W), 3 frames (0.25 s) in the air, the landing."""
    rng = np.random.default_rng(3)
    push = [_noisy(feet(load=x), rng) for x in (1.2, 1.6, 1.3)]
    frames = stand(24, rng) + push + [ZERO] * 3 + [_noisy(feet(load=2.0), rng)] + stand(5, rng)
    assert kinds(frames) == ["valid"] * len(frames)


def test_a_flight_longer_than_flight_max_is_dead():
    rng = np.random.default_rng(4)
    n = int(round(FL.FaultParams().flight_max * RATE))
    frames = stand(24, rng) + [_noisy(feet(load=1.6), rng)] + [ZERO] * 20
    got = kinds(frames)
    assert got[25:25 + n] == ["valid"] * n and got[25 + n:] == ["dead"] * (20 - n)
    v = FL.classify(frames, SPEC)[-1]
    assert "longer than a flight" in v.detail


def test_a_push_off_too_long_ago_does_not_count():
    rng = np.random.default_rng(5)
    frames = stand(24, rng) + [_noisy(feet(load=1.6), rng)] + stand(7, rng) + [ZERO]
    assert kinds(frames)[-1] == "dead"      # the peak lies 8 frames (0.67 s) back, outside the 0.5 s window


def test_stepping_off_across_an_edge_is_valid_for_as_long_as_it_lasts():
    """Rule 2: the last foot on the pad touches the front edge, carrying half the weight, then nothing."""
    rng = np.random.default_rng(6)
    going = [_noisy(feet(load=x, rows=(0, 24), only="left"), rng) for x in (1.0, 0.5)]
    frames = stand(24, rng) + going + [ZERO] * 60
    assert kinds(frames) == ["valid"] * len(frames)
    # the same half load away from the edges is a dead pad, not a step off
    inside = [_noisy(feet(load=x, only="left"), rng) for x in (1.0, 0.5)]
    assert kinds(stand(24, rng) + inside + [ZERO])[-1] == "dead"
    # and full load at the edge, then nothing: dead (a foot at the edge still carried the user)
    edge_full = [_noisy(feet(load=1.0, rows=(0, 24)), rng)]
    assert kinds(stand(24, rng) + edge_full + [ZERO])[-1] == "dead"


def test_rising_onto_a_toe_then_off_is_valid():
    """Rule 2: the load drains to a toe (5 % of the weight) before the pad empties."""
    rng = np.random.default_rng(7)
    toe = np.zeros(SPEC.shape, dtype=np.uint8)
    toe[21:23, 31:34] = 40
    frames = stand(24, rng) + [_noisy(feet(load=0.5), rng), toe] + [ZERO] * 30
    assert kinds(frames) == ["valid"] * len(frames)


# ---------------------------------------------------------------------------------------
# stuck sensels
# ---------------------------------------------------------------------------------------
def test_a_stuck_sensel_is_masked_until_it_changes():
    rng = np.random.default_rng(8)
    n_stuck = int(round(FL.FaultParams().stuck_time * RATE))
    frames = stand(60, rng)
    for f in frames[:40]:
        f[2, 70] = 180                           # stuck high, far from the feet
    vs = FL.classify(frames, SPEC)
    assert all(v.kind == "valid" for v in vs)
    masked = [i for i, v in enumerate(vs) if v.stuck]
    assert masked == list(range(n_stuck, 40))   # unchanged for 2 s (frames 0..24): stuck from frame 24
    assert all(vs[i].frame[2, 70] == 0 and frames[i][2, 70] == 180 for i in masked)
    np.testing.assert_array_equal(vs[30].frame[20:44], frames[30][20:44])   # the feet untouched
    assert vs[40].frame[2, 70] == 0 and vs[39].stuck == 1                  # reading changed: used again


def test_low_and_top_levels_may_hold_still():
    """A rim sensel at level 3 and a saturated heel hold their reading for 5 s without being stuck."""
    rng = np.random.default_rng(9)
    frames = stand(60, rng)
    for f in frames:
        f[19, 30] = 3
        f[30, 31] = 255
    vs = FL.classify(frames, SPEC)
    assert not any(v.stuck for v in vs)
    low = int(round(FL.FaultParams().stuck_time_low * RATE))
    frames = stand(low + 2, rng)
    for f in frames:
        f[19, 30] = 3
    assert [v.stuck for v in FL.classify(frames, SPEC)][-3:] == [0, 1, 1]


# ---------------------------------------------------------------------------------------
# streaming, parameters
# ---------------------------------------------------------------------------------------
def test_batch_equals_stream_and_step_is_pure():
    rng = np.random.default_rng(10)
    frames = stand(30, rng) + [None, ZERO, ZERO, np.full(SPEC.shape, 255, dtype=np.uint8)] + stand(5, rng)
    batch = FL.classify(np.stack([f if isinstance(f, np.ndarray) else ZERO for f in frames]), SPEC)
    assert len(batch) == len(frames)
    state = FL.initial_state(SPEC)
    for fr, b in zip(frames, FL.classify(frames, SPEC)):
        s0 = state
        state, v = FL.step(state, fr)
        assert FL.step(s0, fr)[1].kind == v.kind == b.kind
    with pytest.raises(ValueError):
        state.prev[0, 0] = 1


def test_params_validate():
    with pytest.raises(ValidationError):
        FL.FaultParams(flight_max=0)
    with pytest.raises(ValidationError):
        FL.FaultParams(unload_ratio=0.7, edge_ratio=0.6)
    with pytest.raises(ValidationError):
        FL.FaultParams(stuck_time=float("nan"))
    with pytest.raises(ValidationError):
        FL.initial_state("pad")


# ---------------------------------------------------------------------------------------
# real data: the default sessions are clean, real hops and jogs leave the pad as flights
# ---------------------------------------------------------------------------------------
@pytest.mark.slow
def test_default_data_has_no_fault():
    from footsee.synth import sessions as S

    db, tests = S.load_default()
    for take in list(db.takes) + [s.takes[0] for s in tests[:2]]:
        vs = FL.classify(take.pressure.frames, take.pressure.spec)
        assert all(v.kind == "valid" and v.stuck == 0 for v in vs), take.name


@pytest.mark.shared
@pytest.mark.slow
def test_real_hops_and_jogs_leave_the_pad_as_flights(hdm05_dir):
    """HDM05 hops, jogs and kicks on the simulated pad: their zero frames are flights or steps off."""
    from footsee.io.loader import find_takes
    from footsee.synth.real_sessions import load_real_takes, real_session

    refs = [r for r in find_takes(hdm05_dir) if any(k in r.name for k in ("hopBothLegs", "jogLeftCircle"))][::3]
    takes = load_real_takes(hdm05_dir, refs=refs, mirror=False)
    assert len(takes) >= 10
    zero = dead = 0
    for t in takes:
        take = real_session(t, seed=1).takes[0]
        for v in FL.classify(take.pressure.frames, take.pressure.spec):
            zero += v.kind == "valid" and not v.frame.any()
            dead += v.kind == "dead"
    assert zero >= 10 and dead == 0
