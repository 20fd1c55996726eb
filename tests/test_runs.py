"""footsee.runs: the run finders against hand-worked cases and a plain frame-by-frame loop."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from footsee.runs import STANCE_FRACTION, stance_runs, true_runs


def _stance_loop(force, fraction, min_frames):
    """The stance finder as the pad validation first wrote it: one frame at a time."""
    f = np.asarray(force, dtype=float)
    on = f > fraction * f.max()
    runs, start = [], None
    for i, v in enumerate(np.append(on, False)):
        if v and start is None:
            start = i
        elif not v and start is not None:
            if start > 0 and i < f.size and i - start >= min_frames:
                runs.append(slice(start, i))
            start = None
    return runs


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from([0.0, 0.01, 0.3, 1.0, 5.0]), min_size=1, max_size=60),
       st.sampled_from([STANCE_FRACTION, 0.5]), st.integers(1, 6))
def test_stance_runs_equal_the_frame_loop(force, fraction, min_frames):
    assert stance_runs(force, fraction, min_frames) == _stance_loop(force, fraction, min_frames)


def test_stance_runs_drop_the_incomplete_and_the_short():
    force = np.array([3, 3, 0, 0, 2, 2, 2, 2, 2, 0, 1, 1, 0, 4])
    assert stance_runs(force) == [slice(4, 9)]  # [0, 2) and [13, 14) touch the ends, [10, 12) is short
    assert stance_runs(force, min_frames=2) == [slice(4, 9), slice(10, 12)]
    assert stance_runs(force, fraction=0.6, min_frames=1) == []  # only the end runs exceed 2.4
    assert stance_runs(np.zeros(8)) == []


def test_true_runs_cover_exactly_the_true_frames():
    rng = np.random.default_rng(0)
    m = rng.random(200) < 0.4
    back = np.zeros_like(m)
    for a, b in true_runs(m):
        assert m[a:b].all() and (a == 0 or not m[a - 1]) and (b == m.size or not m[b])
        back[a:b] = True
    np.testing.assert_array_equal(back, m)
