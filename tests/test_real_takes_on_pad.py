"""Every real take in the shared mocap folders goes through the pad simulator into a synchronized Take."""

import warnings

import numpy as np
import pytest

from footsee.database import Take
from footsee.io.loader import load_takes
from footsee.pressure import PAPER_PAD
from footsee.synth.pad_model import simulate_pad


@pytest.fixture(scope="module")
def real_takes(shared_dir):
    takes = []
    for sub in ("mocap/hdm05", "mocap/bandai"):
        folder = shared_dir / sub
        if folder.exists():
            takes += list(load_takes(folder, common=True, progress=False))
    if not takes:
        pytest.skip(f"no mocap takes below {shared_dir}")
    return takes


def test_every_real_take_simulates_in_sync(real_takes):
    assert len(real_takes) >= 188 + 19
    n_pad = 0
    for m in real_takes:
        m60 = m.resample(60.0)  # HDM05 120 Hz -> 60 Hz, Bandai 30 Hz -> 60 Hz
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # 60 Hz is a whole multiple of 12 Hz: no resampling warning
            sim = simulate_pad(m60, PAPER_PAD, rng=0)
        p = sim.pressure
        assert p.frames.dtype == np.uint8, m.name
        assert p.frames.shape == (m60.n_frames // 5, 64, 80), m.name
        np.testing.assert_allclose(p.timestamps, np.arange(len(p)) / 12.0)
        assert sim.frames_per_pad == 5
        assert sim.total_force.shape == (len(p),) and np.all(np.isfinite(sim.total_force))
        take = Take(m.name, m60, p, (), m.performer)  # validates that both clocks line up
        assert take.ratio == 5
        n_pad += len(p)
        # something is on the pad within the first second of every standing take (the HDM05 "cut"
        # takes start mid-motion: 3 of 193 start airborne or with both soles above the floor, a hop,
        # a jog and an elbow-to-knee, loaded from their 3rd or 4th pad frame)
        if "lieDown" not in m.name:
            assert p.frames[:12].any(), m.name
    assert n_pad > 3000
