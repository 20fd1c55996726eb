"""The compiled feature kernel against today's numpy implementation, bit for bit (paper §4.2).

Every field of every frame is compared as bytes (so -0.0 against 0.0, or two NaN
payloads, would count as differences): on the default test sessions, on
hand-made streams (touching and crossing feet, empty frames, single sensels,
saturated frames), and on random streams drawn by hypothesis over every
parameter combination. Batch, streaming and a batch cut in two chunks all meet
the reference.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import footsee.features as F
from footsee.errors import ValidationError
from footsee.features import api
from footsee.pressure import PadSpec

pytestmark = pytest.mark.skipif("numba" not in F.available_backends(), reason="numba is not installed")

SPEC = PadSpec()
FIELDS = ("vector", "cop", "cop_valid", "labels", "foot_present", "foot_cop", "areas", "foot_force", "ankle",
          "ankle_cell", "ankle_valid", "hu_raw")


def assert_bitwise(a, b, what=""):
    for name in FIELDS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.dtype == y.dtype and x.shape == y.shape, (what, name)
        if x.tobytes() != y.tobytes():
            frames = [t for t in range(len(x)) if x[t].tobytes() != y[t].tobytes()] if x.ndim else []
            raise AssertionError(f"{what}: {name} differs from the reference in frames {frames[:5]}")


def all_paths_equal(frames, spec, params, cut=None):
    """Batch, streaming and two chunks of the kernel against the reference's batch; the end states too."""
    ref_state, ref = F.batch_step(F.initial_state(spec, params), frames, backend="numpy")
    state, got = F.batch_step(F.initial_state(spec, params), frames, backend="numba")
    assert_bitwise(got, ref, "batch")
    assert state == ref_state
    s, outs = F.initial_state(spec, params), []
    for f in frames:
        s, o = F.step(s, f, backend="numba")
        outs.append(o)
    assert_bitwise(F.FeatureSet.from_frames(outs, spec, params), ref, "streaming")
    assert s == ref_state
    cut = len(frames) // 2 if cut is None else cut
    s1, a = F.batch_step(F.initial_state(spec, params), frames[:cut], backend="numba")
    s2, b = F.batch_step(s1, frames[cut:], backend="numba")
    both = F.FeatureSet(**{n: np.concatenate([getattr(a, n), getattr(b, n)]) for n in FIELDS}, spec=spec,
                        params=params)
    assert_bitwise(both, ref, "two chunks")
    assert s2 == ref_state
    # the reference's own streaming, from a state the kernel left
    s3, c = F.batch_step(s1, frames[cut:], backend="numpy")
    assert_bitwise(c, b, "reference continuing the kernel's state")
    assert s3 == s2


# -- hand-made streams --------------------------------------------------------------

def _block(frame, r0, r1, c0, c1, level):
    frame[r0:r1, c0:c1] = level
    return frame


def _hand_made() -> np.ndarray:
    z = np.zeros(SPEC.shape, np.uint8)
    rng = np.random.default_rng(11)
    frames = [z.copy()]
    frames.append(_block(z.copy(), 20, 44, 20, 28, 60) | _block(z.copy(), 20, 44, 52, 60, 60))  # two feet
    frames.append(_block(z.copy(), 20, 44, 30, 38, 90) | _block(z.copy(), 22, 46, 38, 46, 70))  # touching
    frames.append(_block(z.copy(), 20, 44, 40, 48, 80) | _block(z.copy(), 25, 49, 44, 52, 50))  # crossing
    single = z.copy()
    single[5, 7] = 200
    frames.append(single)                                                                         # one sensel
    frames.append(np.full(SPEC.shape, 255, np.uint8))                                             # saturated
    frames.append(_block(z.copy(), 0, 64, 0, 80, 1))                                               # all level 1
    sparse = z.copy()
    sparse.flat[rng.choice(sparse.size, 40, replace=False)] = rng.integers(1, 256, 40)
    frames.append(sparse)                                                                         # noise only
    frames.append(_block(z.copy(), 0, 24, 70, 80, 120))                                           # at the edge
    frames.append(_block(z.copy(), 40, 64, 0, 10, 120) | _block(z.copy(), 40, 64, 11, 13, 3))
    return np.stack(frames + frames[::-1] + [z])


@pytest.mark.parametrize("segmentation", F.SEGMENTATIONS)
@pytest.mark.parametrize("left_right", F.LEFT_RIGHT_RULES)
@pytest.mark.parametrize("hu_source", F.HU_SOURCES)
def test_hand_made_stream_every_rule(segmentation, left_right, hu_source):
    params = F.FeatureParams(segmentation=segmentation, left_right=left_right, hu_source=hu_source)
    all_paths_equal(_hand_made(), SPEC, params)


def test_hand_made_stream_other_settings():
    frames = _hand_made()
    for params in (F.FeatureParams(connectivity=2, min_foot_sensels=1, contact_level=40, ankle_rows=1),
                   F.FeatureParams(hu_scaling="raw", load_features=False, offset_features=False),
                   F.FeatureParams(box_length=0.6, box_width=0.05, full_contact_fraction=0.0, offset_time=np.inf),
                   F.FeatureParams(load_calibration_frames=1, offset_time=0.01, max_cross_width=0.5,
                                   hu_log_eps=1e-9, hu_source="pressure")):
        all_paths_equal(frames, SPEC, params, cut=7)


def test_other_pad_and_small_pad():
    spec = PadSpec(rows=37, cols=29, pitch=0.02, rate=30.0, x0=0.3, z0=-0.2)  # rows * cols not a multiple of 8
    rng = np.random.default_rng(5)
    frames = np.zeros((12,) + spec.shape, np.uint8)
    for t in range(12):
        for _ in range(rng.integers(0, 4)):
            r, c = rng.integers(0, spec.rows - 6), rng.integers(0, spec.cols - 4)
            frames[t, r:r + rng.integers(1, 7), c:c + rng.integers(1, 5)] = rng.integers(1, 256)
    all_paths_equal(frames, spec, F.FeatureParams())
    all_paths_equal(frames, spec, F.FeatureParams(segmentation="box", left_right="facing", connectivity=2))


# -- the default data ---------------------------------------------------------------

@pytest.fixture(scope="module")
def default_sessions():
    from footsee.synth.sessions import load_default
    return load_default()[1]


@pytest.mark.slow
def test_default_sessions_bitwise(default_sessions):
    """Every frame of the four default test sessions (about 8,000 pad frames) with the default
    features; session 1 also with the paper's rules; streaming on a stretch of session 2."""
    for k, sess in enumerate(default_sessions):
        for take in sess.takes:
            pad = take.pressure
            ref = F.extract_features(pad, backend="numpy")
            assert_bitwise(F.extract_features(pad, backend="numba"), ref, f"session {k + 1}")
    pad = default_sessions[0].takes[0].pressure
    paper = F.FeatureParams(load_features=False, offset_features=False, segmentation="box", left_right="facing")
    assert_bitwise(F.extract_features(pad, params=paper, backend="numba"),
                   F.extract_features(pad, params=paper, backend="numpy"), "paper's rules")
    all_paths_equal(default_sessions[1].takes[0].pressure.frames[200:320], SPEC, F.FeatureParams())


# -- random streams (hypothesis) ------------------------------------------------------

@st.composite
def streams(draw):
    """A few frames of footprint-like blocks: feet apart, touching or crossing, appearing and lifting,
    with noise sensels, single sensels, saturation and empty frames."""
    T = draw(st.integers(1, 7))
    seed = draw(st.integers(0, 2 ** 32 - 1))
    rng = np.random.default_rng(seed)
    frames = np.zeros((T,) + SPEC.shape, np.uint8)
    kind = draw(st.sampled_from(["apart", "touching", "crossing", "noise", "mixed"]))
    for t in range(T):
        f = frames[t]
        if rng.random() < 0.15:
            continue  # an empty frame
        if rng.random() < 0.05:
            f[:] = 255  # saturated
            continue
        n_feet = int(rng.integers(0, 3))
        for k in range(n_feet):
            h, w = int(rng.integers(3, 26)), int(rng.integers(2, 11))
            r0 = int(rng.integers(0, SPEC.rows - h + 1))
            if kind == "apart":
                c0 = int(rng.integers(0, 30)) if k == 0 else int(rng.integers(45, SPEC.cols - w + 1))
            elif kind == "touching":
                c0 = 30 if k == 0 else 30 + w - int(rng.integers(0, 2))
            elif kind == "crossing":
                c0 = int(rng.integers(28, 40))
            else:
                c0 = int(rng.integers(0, SPEC.cols - w + 1))
            f[r0:r0 + h, c0:c0 + w] = np.maximum(f[r0:r0 + h, c0:c0 + w],
                                                 rng.integers(1, 256, (h, w)) if rng.random() < 0.5
                                                 else rng.integers(1, 256))
        for _ in range(int(rng.integers(0, 12))):  # noise and single sensels
            f[rng.integers(0, SPEC.rows), rng.integers(0, SPEC.cols)] = rng.integers(1, 256)
    return frames


params_strategy = st.builds(
    F.FeatureParams,
    segmentation=st.sampled_from(F.SEGMENTATIONS), left_right=st.sampled_from(F.LEFT_RIGHT_RULES),
    hu_source=st.sampled_from(F.HU_SOURCES), hu_scaling=st.sampled_from(F.HU_SCALINGS),
    connectivity=st.sampled_from((1, 2)), min_foot_sensels=st.integers(1, 8), contact_level=st.integers(1, 60),
    box_length=st.sampled_from((0.1, 0.3, 0.5)), box_width=st.sampled_from((0.03, 0.13, 0.3)),
    full_contact_fraction=st.sampled_from((0.0, 0.4, 0.7, 1.0)), ankle_rows=st.integers(1, 4),
    load_features=st.booleans(), offset_features=st.booleans(), load_calibration_frames=st.integers(1, 4),
    offset_time=st.sampled_from((0.05, 4.0, float("inf"))), max_cross_width=st.sampled_from((0.05, 0.13, 0.5)))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(frames=streams(), params=params_strategy)
def test_random_streams_bitwise(frames, params):
    all_paths_equal(frames, SPEC, params)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(frames=streams(), params=params_strategy, data=st.data())
def test_segment_frame_bitwise(frames, params, data):
    """One frame with a drawn memory: the last pair and any previous label image."""
    t = data.draw(st.integers(0, len(frames) - 1))
    pair = data.draw(st.none() | st.tuples(st.tuples(st.floats(0, 63), st.floats(0, 79)),
                                            st.tuples(st.floats(0, 63), st.floats(0, 79))))
    prev = data.draw(st.none() | st.sampled_from(["ints", "int8"]))
    if prev is not None:
        rng = np.random.default_rng(t)
        img = rng.integers(0, 4, SPEC.shape)
        prev = img.astype(np.int8) if prev == "int8" else img * 7 % 5
    ref = F.segment_frame(frames[t], SPEC, params, pair, prev, backend="numpy")
    got = F.segment_frame(frames[t], SPEC, params, pair, prev, backend="numba")
    assert got[0].tobytes() == ref[0].tobytes() and got[0].dtype == ref[0].dtype
    assert got[1] == ref[1]


# -- the switch ------------------------------------------------------------------------

def test_backend_switch(monkeypatch):
    assert F.BACKENDS == ("numba", "numpy") and F.default_backend() == "numba"
    monkeypatch.setenv("FOOTSEE_FEATURES_BACKEND", "numpy")
    assert F.default_backend() == "numpy"
    monkeypatch.setenv("FOOTSEE_FEATURES_BACKEND", "fortran")
    with pytest.raises(ValidationError, match="backend"):
        F.extract_features(np.zeros((1,) + SPEC.shape, np.uint8))
    monkeypatch.delenv("FOOTSEE_FEATURES_BACKEND")
    with pytest.raises(ValidationError, match="backend"):
        F.step(F.initial_state(), np.zeros(SPEC.shape, np.uint8), backend="cuda")
    monkeypatch.setattr(api, "_compiled", lambda: None)  # numba missing: the reference is the default
    assert F.available_backends() == ("numpy",) and F.default_backend() == "numpy"
    with pytest.raises(ValidationError, match="numba"):
        F.extract_features(np.zeros((1,) + SPEC.shape, np.uint8), backend="numba")


def test_empty_batch_and_non_contiguous_input():
    params = F.FeatureParams()
    s0, first = F.batch_step(F.initial_state(SPEC, params), _hand_made()[:3])
    s1, none = F.batch_step(s0, np.zeros((0,) + SPEC.shape, np.uint8))
    assert len(none) == 0 and s1 == s0
    frames = _hand_made()
    strided = np.ascontiguousarray(frames[:, :, ::-1])[:, :, ::-1]  # a reversed view: not C-contiguous
    assert not strided.flags.c_contiguous
    assert_bitwise(F.extract_features(strided, SPEC), F.extract_features(frames, SPEC, backend="numpy"))


def test_frame_features_are_read_only_views():
    s, ff = F.step(F.initial_state(), _hand_made()[1])
    for name in FIELDS:
        v = getattr(ff, name)
        if name != "cop_valid":
            assert not v.flags.writeable, name
    assert isinstance(ff.cop_valid, bool) and ff.vector.shape == (14,) and ff.foot_cop.shape == (2, 2)


def test_kernel_cache_key_holds_the_sources_digest():
    """numba checks a cached entry point against its own file only; the digest of every kernel module,
    held in the entry point's closure (which numba's cache key hashes), makes an edit anywhere recompile."""
    from footsee.features.compiled import _jit, kernel
    cells = [c.cell_contents for c in kernel.run.py_func.__closure__]
    assert cells == [_jit.source_digest()]


@pytest.mark.shared
def test_real_mocap_takes_on_the_pad_bitwise(hdm05_dir):
    """Pad frames simulated from real motion capture (every eighth HDM05 take: each class of motion,
    several performers): the kernel gives the reference's features bit for bit."""
    from footsee.io.loader import find_takes, iter_takes
    from footsee.pressure import PAPER_PAD
    from footsee.synth.pad_model import simulate_pad
    refs = find_takes(hdm05_dir)[::8]
    assert refs, f"no takes in {hdm05_dir}"
    for m in iter_takes(refs, progress=False):
        pad = simulate_pad(m.resample(60.0), PAPER_PAD, rng=0).pressure
        assert_bitwise(F.extract_features(pad, backend="numba"), F.extract_features(pad, backend="numpy"), m.name)
