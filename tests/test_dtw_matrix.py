"""DTW through dtaidistance's matrix API: the same numbers as the former pair-by-pair calls.

The DTW matcher (footsee.matchers.DTWMatcher) and the whole-segment DTW of
the offline ceilings (footsee.ceiling.segment_dtw_distances) take one block
of ``dtw_ndim.distance_matrix_fast``; before, they called
``dtw_ndim.distance_fast`` pair by pair in Python loops. The reference here
is that loop, written out, and a few DTW distances worked by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
from dtaidistance import dtw_ndim

from footsee.ceiling import ActionSample, segment_dtw_distances
from footsee.matchers import DTWMatcher


def _pairwise_matcher(templates, window, variance, band):
    """The former DTWMatcher._distances: whitened windows, distance_fast per template, squared."""
    scale = np.sqrt(np.where(variance > 0, 1.0 / np.where(variance > 0, variance, 1.0), 0.0))
    w = np.ascontiguousarray(window * scale)
    out = np.array([dtw_ndim.distance_fast(np.ascontiguousarray(t * scale), w, window=band) for t in templates])
    return out * out


@pytest.mark.parametrize("band", [None, 1, 3])
def test_dtw_matcher_equals_the_pairwise_loop(band):
    rng = np.random.default_rng(11)
    templates = rng.standard_normal((25, 17, 14))
    variance = rng.uniform(0.2, 3.0, 14)
    variance[3] = 0.0  # an ignored dimension
    m = DTWMatcher(variance, window=band).fit(templates)
    for _ in range(5):
        window = rng.standard_normal((17, 14))
        np.testing.assert_array_equal(m.distances(window), _pairwise_matcher(templates, window, variance, band))
    # a template as the query: distance 0 to itself, found first
    idx, dist = m.match(templates[7])
    assert (idx, dist) == (7, 0.0)


def test_dtw_matcher_hand_computed():
    """1-D windows with unit variance: squared DTW = the sum of squared differences along the best path."""
    templates = np.array([[[0.0], [1.0], [2.0], [2.0]],    # the query delayed by one frame
                          [[0.0], [2.0], [2.0], [2.0]]])
    query = np.array([[0.0], [0.0], [1.0], [2.0]])
    d = DTWMatcher(np.ones(1)).fit(templates).distances(query)
    # first: the query's 0, 0 meet the template's 0, then 1 meets 1 and 2 meets both 2s: 0.
    # second: the query's 0, 0, 1 meet the template's leading 0 (0 + 0 + 1), its 2 meets the three 2s (0):
    # 1, where lockstep costs 0 + 4 + 1 + 0 = 5.
    np.testing.assert_allclose(d, [0.0, 1.0], atol=1e-12)
    np.testing.assert_array_equal(d, _pairwise_matcher(templates, query, np.ones(1), None))


def _samples(rng, n, dims=14):
    out = []
    for i in range(n):
        T = int(rng.integers(6, 60))
        feats = rng.standard_normal((T + 10, dims))
        out.append(ActionSample(f"label{i % 3}", f"take{i}", 2, 3, 3 + T, feats))
    return out


@pytest.mark.parametrize("band", [None, 4])
def test_segment_dtw_equals_the_pairwise_loop(band):
    rng = np.random.default_rng(5)
    test, train = _samples(rng, 9), _samples(rng, 13)
    variance = rng.uniform(0.5, 2.0, 14)
    scale = np.sqrt(1.0 / variance)
    ref = np.array([[dtw_ndim.distance_fast(np.ascontiguousarray(a.segment * scale),
                                            np.ascontiguousarray(b.segment * scale), window=band)
                     for b in train] for a in test])
    D = segment_dtw_distances(test, train, variance, band=band)
    assert D.shape == (9, 13)
    np.testing.assert_array_equal(D, ref * ref)
    # each sample against itself: zero on the diagonal
    assert np.all(np.diag(segment_dtw_distances(train, train, variance, band=band)) == 0.0)
    assert segment_dtw_distances([], train, variance).shape == (0, 13)
