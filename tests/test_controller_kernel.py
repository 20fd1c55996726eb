"""footsee.controller.kernel: the compiled render core against its numpy reference, and the backend switch.

Known answers: the numpy path is :func:`footsee.quat.interpolate_frames` and
:func:`footsee.skeleton.fk_arrays` (each tested against ``Rotation``); the
compiled kernel must give the same poses and ankles to 1e-12 on random clips
(quaternion sign flips, near-equal neighbours, positions outside the clip,
one- and two-frame clips, with and without a displacement), and whole
controller runs must not depend on the backend.
"""

from __future__ import annotations

import doctest

import numpy as np
import pytest

from footsee import controller as C
from footsee.controller import kernel as K
from footsee.errors import ValidationError
from footsee.skeleton import fk_arrays
from test_controller import db, model, take  # noqa: F401  (fixtures)

pytestmark = pytest.mark.skipif("numba" not in K.available_backends(), reason="numba does not import here")


def _clip(rng, T, J, near=False):
    q = rng.normal(size=(T, J, 4))
    if near:  # neighbours equal up to 1e-12 (the slerp's linear branch) or exactly opposite in sign
        q[1:] = q[:1] * np.where(rng.random((T - 1, J, 1)) < 0.5, -1.0, 1.0) + 1e-12 * rng.normal(size=(T - 1, J, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


@pytest.mark.parametrize("seed", range(6))
def test_compiled_equals_numpy(take, seed):
    rng = np.random.default_rng(seed)
    sk = take.motion.skeleton
    ankles = (sk.role("ankle", "left"), sk.role("ankle", "right"))
    J = sk.n_joints
    for T in (1, 2, 7, 40):
        quats = _clip(rng, T, J, near=bool(seed % 2) and T > 1)
        r = int(rng.integers(1, 8))
        us = rng.uniform(-2.0, T + 2.0, size=r)
        us[0] = float(min(T - 1, 1))  # an integer position
        root = rng.normal(size=(r, 3))
        for rv in (None, 0.3 * rng.normal(size=(J, 3))):
            w = rng.uniform(0, 1, size=r)
            qa, aa = K.pose_numpy(sk, ankles, quats, us, rv, w, root)
            qb, ab = K.pose_compiled(sk, ankles, quats, us, rv, w, root)
            np.testing.assert_allclose(qb, qa, atol=1e-12, rtol=0)
            np.testing.assert_allclose(ab, aa, atol=1e-12, rtol=0)
            np.testing.assert_allclose(ab, fk_arrays(sk, qb, root, ankles), atol=1e-12, rtol=0)


def test_backend_choice(monkeypatch):
    assert K.resolve("numba") == "numba" and K.resolve("numpy") == "numpy"
    with pytest.raises(ValidationError, match="controller backend 'fortran'"):
        K.resolve("fortran")
    monkeypatch.setenv("FOOTSEE_CONTROLLER_BACKEND", "numpy")
    assert K.resolve(None) == "numpy"
    monkeypatch.delenv("FOOTSEE_CONTROLLER_BACKEND")
    assert K.resolve(None) == "numba"
    res = doctest.testmod(K)
    assert res.attempted > 0 and res.failed == 0


def test_runs_do_not_depend_on_the_backend(db, model, take):
    frames = take.pressure.frames
    states = {b: C.initial_state(db, model, backend=b) for b in K.BACKENDS}
    assert {b: s.session.kin.backend for b, s in states.items()} == {b: b for b in K.BACKENDS}
    runs = {}
    for b, s in states.items():
        rec = C.Recorder()
        for fr in frames:
            s, out = C.step(s, fr)
            rec.add(out)
        s, out = C.finish(s)
        rec.add(out)
        runs[b] = C.run_from_state(s, rec)
    a, b = runs["numba"], runs["numpy"]
    assert len(a.decisions) >= 3 and len(a.frames) == len(b.frames)
    np.testing.assert_allclose(a.frames.quats, b.frames.quats, atol=1e-12, rtol=0)
    np.testing.assert_allclose(a.frames.root, b.frames.root, atol=1e-12, rtol=0)
    assert [(d.event, d.action, d.output_index) for d in a.decisions] == \
           [(d.event, d.action, d.output_index) for d in b.decisions]
