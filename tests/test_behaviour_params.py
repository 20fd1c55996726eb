"""The behaviours' constant tables (footsee.synth.behaviours.params / action_params): complete and wired in."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from footsee.synth.behaviours import kick, parameter_table, step
from footsee.synth.behaviours import kicks as kicks_module
from footsee.synth.behaviours import steps as steps_module
from footsee.synth.behaviours.action_params import KICK, STEP
from footsee.synth.subject import DATABASE_SUBJECT


def test_every_constant_has_a_unit_and_a_source():
    rows = parameter_table()
    assert len(rows) > 150
    keys = [(r["group"], r["name"]) for r in rows]
    assert len(keys) == len(set(keys))
    for r in rows:
        assert r["unit"], f"{r['group']}.{r['name']} has no unit"
        assert len(r["source"]) >= 10, f"{r['group']}.{r['name']} has no source"
    groups = {r["group"] for r in rows}
    assert {"kick.low", "kick.middle", "kick.high", "punch.high", "step", "weight_transfer", "solve"} <= groups


def test_the_kick_table_sets_the_target_height(monkeypatch):
    """The high kick's ankle target follows KickHeight.ankle_height: 0.58 H, or 0.50 H when changed,
    times the square root of the amplitude (1 times the subject's side factor)."""
    H = DATABASE_SUBJECT.skeleton.height()
    b = kick(DATABASE_SUBJECT, np.random.default_rng(0), "left", "high", speed=1.0, amplitude=1.0)
    root_amp = np.sqrt(b.get("amplitude"))
    assert b.get("target_ankle_height") == pytest.approx(0.58 * H * root_amp, abs=0.005)
    lower = replace(KICK, high=replace(KICK.high, ankle_height=0.50))
    monkeypatch.setattr(kicks_module, "KICK", lower)
    b = kick(DATABASE_SUBJECT, np.random.default_rng(0), "left", "high", speed=1.0, amplitude=1.0)
    assert b.get("target_ankle_height") == pytest.approx(0.50 * H * root_amp, abs=0.005)


def test_the_step_table_clamps_the_step_length(monkeypatch):
    b = step(DATABASE_SUBJECT, np.random.default_rng(0), "left", "forward", distance=0.2, speed=1.0, hold=0.3)
    assert b.get("distance") == pytest.approx(0.2)
    monkeypatch.setattr(steps_module, "STEP", replace(STEP, distance_max=0.1))
    b = step(DATABASE_SUBJECT, np.random.default_rng(0), "left", "forward", distance=0.2, speed=1.0, hold=0.3)
    assert b.get("distance") == pytest.approx(0.1)
    assert b.get("displacement_z") == pytest.approx(0.1)
