"""The compiled pad simulator against its numpy reference (``simulate_pad(..., engine="reference")``).

The compiled stages compute the same formulas one instant at a time; only the
order of the sums over a sole's samples and the 3 x 3 solve differ. Stated
tolerances: forces and the load share to 1e-9 (relative to body weight), COPs
to 1e-9 m; the uint8 frames, the foot labels and the contact flags identical.
Known answers: procedural motions (standing, squats, foot lifts, sways) with
the default sensor, with subframes and dead sensels, with a noisy sensor that
draws noise for every sensel, and random motions (hypothesis); and the whole
default data, whose frames the compiled engine built, re-simulated by the
reference.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from footsee.errors import ValidationError
from footsee.motion import Motion
from footsee.pressure import PAPER_PAD
from footsee.skeleton import common_skeleton
from footsee.synth.pad_model import PadModelParams, PadPlacement, simulate_pad
from footsee.synth.sessions import take_pad_params

SK = common_skeleton(1.75)
J = SK.n_joints


def swaying(seconds: float = 6.0, seed: int = 0, amplitude: float = 1.0, rate: float = 60.0) -> Motion:
    """Knee bends, alternating foot lifts and trunk sway with random phases (both feet load, lift, roll)."""
    rng = np.random.default_rng(seed)
    T = int(seconds * rate)
    t = np.arange(T) / rate
    rv = np.zeros((T, J, 3))
    f = rng.uniform(0.2, 0.5, 4)
    ph = rng.uniform(0, 2 * np.pi, 4)
    bend = 0.25 * amplitude * (1 - np.cos(2 * np.pi * f[0] * t + ph[0]))
    for side, phase in (("l", ph[1]), ("r", ph[1] + np.pi)):
        lift = np.clip(np.sin(2 * np.pi * f[1] * t + phase), 0, None) ** 2 * 0.6 * amplitude
        rv[:, SK.index(f"hip_{side}"), 0] = -(bend + lift) / 2
        rv[:, SK.index(f"knee_{side}"), 0] = bend + lift
        rv[:, SK.index(f"ankle_{side}"), 0] = -bend / 2 + 0.1 * np.sin(2 * np.pi * f[2] * t + ph[2])
    rv[:, 0, 0] = 0.03 * np.sin(2 * np.pi * f[3] * t + ph[3])
    root = np.tile(SK.offsets[0], (T, 1))
    root[:, 1] -= 0.05 * bend
    root[:, 0] += 0.03 * np.sin(2 * np.pi * 0.2 * t + ph[3])
    return Motion(SK, Rotation.from_rotvec(rv), root, rate, name="swaying")


def assert_engines_agree(motion, params=None, rng=3, placement=None, spec=PAPER_PAD):
    ref = simulate_pad(motion, spec, params, rng=rng, placement=placement, engine="reference")
    fast = simulate_pad(motion, spec, params, rng=rng, placement=placement)
    np.testing.assert_array_equal(fast.pressure.frames, ref.pressure.frames)
    np.testing.assert_array_equal(fast.foot_labels, ref.foot_labels)
    np.testing.assert_array_equal(fast.heel_contact, ref.heel_contact)
    np.testing.assert_array_equal(fast.forefoot_contact, ref.forefoot_contact)
    bw = ref.body_mass * 9.81
    np.testing.assert_allclose(fast.total_force, ref.total_force, rtol=0, atol=1e-9 * bw)
    np.testing.assert_allclose(fast.force_on_pad, ref.force_on_pad, rtol=0, atol=1e-9 * bw)
    np.testing.assert_allclose(fast.load_share, ref.load_share, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.cop, ref.cop, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(fast.ankle_xz, ref.ankle_xz)
    np.testing.assert_array_equal(fast.com, ref.com)
    return ref, fast


@pytest.mark.parametrize("params", [
    PadModelParams(),
    PadModelParams(subframes=5, dead_fraction=0.02),
    PadModelParams(noise_add_kpa=0.5),  # noise reaches the threshold: drawn for every sensel
    PadModelParams(gain_sd=0.0, noise_mult_sd=0.0, noise_add_kpa=0.0),
], ids=["default", "subframes-dead", "dense-noise", "noiseless"])
def test_compiled_matches_the_reference(params):
    ref, _ = assert_engines_agree(swaying(8.0, seed=1), params)
    assert ref.pressure.frames.any() and (ref.load_share[:, 0] == 1).any() and (ref.load_share[:, 1] == 1).any()


def test_compiled_matches_on_an_identity_placement_and_another_pad():
    """A take placed as it is (its samples on regular positions) and a finer, faster pad."""
    assert_engines_agree(swaying(4.0, seed=2), placement=PadPlacement.identity(PAPER_PAD))
    spec = PAPER_PAD.with_(pitch=0.00635, rows=128, cols=160, rate=20.0)
    assert_engines_agree(swaying(3.0, seed=3), spec=spec)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), amplitude=st.floats(0.2, 1.6), noise_seed=st.integers(0, 100))
def test_compiled_matches_on_random_motions(seed, amplitude, noise_seed):
    assert_engines_agree(swaying(3.0, seed=seed, amplitude=amplitude), rng=noise_seed)


def test_unknown_engine_is_refused():
    with pytest.raises(ValidationError, match="engine"):
        simulate_pad(swaying(1.0), engine="gpu")


@pytest.mark.slow
def test_both_engines_rebuild_the_default_data_frame_for_frame(default_paths):
    """Every take of the default data, re-simulated by each engine with its recorded mass and noise
    seed: the uint8 frames it holds (about 20,000 pad frames)."""
    from footsee.database import load_database

    n = 0
    for path in default_paths.values():
        for take in load_database(path).takes:
            for engine in ("compiled", "reference"):
                sim = simulate_pad(take.motion, take.pressure.spec, take_pad_params(take), rng=take.get("pad_seed"),
                                   engine=engine)
                np.testing.assert_array_equal(sim.pressure.frames, take.pressure.frames, err_msg=f"{take.name} {engine}")
            n += len(sim)
    assert n > 19_000


@pytest.fixture(scope="module")
def default_paths():
    from footsee.synth.sessions import ensure_default

    return ensure_default(progress=False)
