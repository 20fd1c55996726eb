"""``footsee bench``'s parts on small data: each figure comes with its reference and honest checks.

No timing is asserted (figures are printed by ``footsee bench``); these tests
check what the figures are made of: the scaled databases, the long recording,
the child process's peak memory report, the kernel/reference equality check,
the recognizer's per-size table and the report's keys.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from footsee.bench.features import check_backends_equal, feature_throughput
from footsee.bench.memory import long_recording
from footsee.bench.recognizer import recognizer_cost
from footsee.bench.report import summary_lines
from footsee.bench.scaled import replicate_takes
from footsee.bench.timing import per_call_ms
from footsee.pressure import PadSpec, PressureSequence
from footsee.recognition import LabelledFeatures, RecognitionParams, build_model, recognize
from footsee.synth.streams import synthetic_feature_stream


def _world(seed=0, d=6):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 1, 18)[:, None]
    pats = {lab: np.sin((k + 1) * np.pi * t + np.arange(d)) * 2.0
            for k, lab in enumerate(["kick/left/high", "step/right/forward", "punch/left/low"])}
    mu, sigma = np.zeros(d), np.full(d, 0.1)
    db = [synthetic_feature_stream(rng, mu, sigma, pats, list(pats), f"db{i}") for i in range(2)]
    test = synthetic_feature_stream(rng, mu, sigma, pats, list(pats)[::-1], "test")
    return db, test


def test_replicated_takes_keep_segments_and_differ_by_noise():
    db, _ = _world()
    big = replicate_takes(db, 4, noise=0.05, seed=1)
    assert len(big) == 8 and [t.take_id for t in big[:3]] == ["db0", "db1", "db0~1"]
    for a, b in zip(big[:2], db):
        assert a is b
    for n, t in enumerate(big[2:]):
        src = db[n % 2]
        assert t.segments == src.segments and t.features.shape == src.features.shape
        d = t.features - src.features
        assert 0 < np.abs(d).max() < 1.0
    assert not np.array_equal(big[2].features, big[4].features)
    assert np.array_equal(replicate_takes(db, 3, seed=1)[2].features, big[2].features)  # seeded
    with pytest.raises(ValueError):
        replicate_takes(db, 0)


def test_a_larger_database_of_copies_still_recognizes_the_stream():
    """Copies with small noise: the 10x database's events name the same labels as the 1x's."""
    db, test = _world()
    p = RecognitionParams()
    labels = [e.label for e in recognize(build_model(db, p), test.features, p) if e.kind == "start"]
    big = [e.label for e in recognize(build_model(replicate_takes(db, 10, noise=0.01), p), test.features, p)
           if e.kind == "start"]
    assert labels and big == labels


def test_the_recognizer_table_has_every_size():
    db, test = _world()
    r = recognizer_cost(db, test.features[:80], factors=(1, 3))
    assert set(r) == {"1x", "3x"}
    assert r["3x"]["takes"] == 3 * r["1x"]["takes"] and r["3x"]["templates"] == 3 * r["1x"]["templates"]
    assert r["1x"]["n"] == 80 and r["1x"]["p99_over_1x"] == 1.0
    assert r["1x"]["median"] <= r["1x"]["p99"] <= r["1x"]["max"]


def test_per_call_ms():
    r = per_call_ms([0.001] * 99 + [0.1])
    assert r["median"] == pytest.approx(1.0) and r["max"] == pytest.approx(100.0) and r["n"] == 100
    assert per_call_ms([])["median"] is None


def test_the_long_recording_repeats_the_sessions_in_turn():
    spec = PadSpec(rows=2, cols=3, rate=12.0)
    a = PressureSequence.from_array(np.full((10, 2, 3), 1), spec)
    b = PressureSequence.from_array(np.full((4, 2, 3), 2), spec)
    rec = long_recording([a, b], 30 / 12 / 60)
    assert len(rec) == 30 and rec.spec == spec
    assert rec.frames[:, 0, 0].tolist() == [1] * 10 + [2] * 4 + [1] * 10 + [2] * 4 + [1] * 2
    assert np.all(np.diff(rec.timestamps) > 0)


def test_the_child_reports_its_own_peak(tmp_path):
    out = tmp_path / "peak.json"
    r = subprocess.run([sys.executable, "-m", "footsee.bench.peak", str(out), "data"], capture_output=True,
                       text=True, timeout=300)
    got = json.loads(out.read_text())
    assert got["exit_code"] == r.returncode == 0
    assert 10 < got["peak_mb"] < 5000


def test_the_feature_figures_check_the_kernel_first():
    rng = np.random.default_rng(0)
    spec = PadSpec()
    frames = np.zeros((20,) + spec.shape, np.uint8)
    frames[:, 20:40, 10:25] = rng.integers(1, 200, (20, 20, 15))
    check_backends_equal(frames, spec)  # raises when the kernel differs
    r = feature_throughput(frames, spec, repeat=1, stream_frames=5)
    assert r["frames"] == 20 and r["stream_frames"] == 5
    assert r["reference"]["batch"] > 0 and r["reference"]["stream"] > 0
    if r["kernel"] is not None:
        assert r["ratio"]["batch"] == pytest.approx(r["kernel"]["batch"] / r["reference"]["batch"])


def test_summary_lines_name_missing_references():
    report = {"features_batch_fps": None, "features_stream_fps": None, "controller_ms": None, "recognizer_ms": None,
              "pad_sim_fps": None, "recognize_peak_mb": None, "sweep_speedup_2_workers": None,
              "references": {}, "notes": ["controller: tests/reference/controller_v0.py not importable here"]}
    assert summary_lines(report) == ["note: controller: tests/reference/controller_v0.py not importable here"]
