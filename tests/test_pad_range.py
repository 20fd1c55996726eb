"""The paper's pad uses its range as a real set-up does: known answers, simulated footwork, real walking.

The target (``footsee.pad_range.PAPER_RANGE_TARGET``): the footwork actions'
peaks (steps and kicks: each action's highest sensel; median over the
set-up's recordings, pooled) at 70-90 % of full scale, fewer than 1 % of the
loaded sensels at the top level. Checked on
simulated sessions of both performers, on the real F-Scan walk regridded onto
the pad (its saturation; its stance peaks reach the top of the range), and the
simulator's kPa against F-Scan's walking peaks (``experiments/pad_range.py``).
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

from footsee.errors import ValidationError
from footsee.pad_range import PAPER_RANGE_TARGET, RangeTarget, full_scale_for, pooled_range_use, range_use, span_peaks
from footsee.paths import PROJECT_ROOT
from footsee.pressure import PAPER_PAD, PressureSequence
from footsee.synth.sessions import build_session
from footsee.synth.subject import DATABASE_SUBJECT, TEST_SUBJECT

if str(PROJECT_ROOT) not in sys.path:
    sys.path.insert(0, str(PROJECT_ROOT))

from experiments import pad_range  # noqa: E402

STEPS_AND_KICKS = [f"step/{s}/{d}" for s in ("left", "right") for d in ("forward", "backward", "left", "right")] + \
    [f"kick/{s}/{e}" for s in ("left", "right") for e in ("low", "middle", "high")]


# -- known answers -------------------------------------------------------------------------------


def test_range_use_known_answers():
    f = np.zeros((6, 64, 80), np.uint8)
    f[0:3, 5, 5] = [10, 128, 20]  # span 1 peaks at 128
    f[3:6, 5, 5] = [255, 255, 30]  # span 2 saturates twice
    f[:, 6, 5] = 1
    use = range_use(PressureSequence.from_array(f, PAPER_PAD), spans=[(0, 3), (3, 6)])
    assert use.n_peaks == 2 and use.n_loaded == 12
    assert use.peak_fraction == pytest.approx((128 + 255) / 2 / 255)
    assert use.saturated_fraction == pytest.approx(2 / 12)
    assert use.median_level == pytest.approx(5.5)  # median of 1 x 6, 10, 20, 30, 128, 255, 255
    assert not use.meets()  # 17 % saturated
    assert use.meets(RangeTarget(0.7, 0.9, 0.2))
    # every frame its own span by default: frames 0..5 peak at 10, 128, 20, 255, 255, 30
    assert range_use(PressureSequence.from_array(f, PAPER_PAD)).peak_fraction == pytest.approx(79 / 255)


def test_range_helpers_reject_bad_input():
    empty = PressureSequence.from_array(np.zeros((2, 64, 80)), PAPER_PAD)
    with pytest.raises(ValidationError, match="no loaded sensel"):
        range_use(empty)
    with pytest.raises(ValidationError, match="no recording"):
        pooled_range_use([])
    with pytest.raises(ValidationError):
        full_scale_for([])
    with pytest.raises(ValidationError):
        full_scale_for([100.0], fraction=0.0)
    with pytest.raises(ValidationError):
        RangeTarget(0.9, 0.7)
    assert span_peaks(np.ones((3, 2, 2)), [(5, 9)]).size == 0
    assert full_scale_for([320.0]) == pytest.approx(400.0)


# -- simulated footwork --------------------------------------------------------------------------


def test_simulated_steps_and_kicks_of_both_performers_meet_the_target():
    """A session of every step and kick by each performer (70 and 57 kg), pooled as the set-up's target
    pools its recordings; each performer alone stays off saturation with peaks in the upper range."""
    takes = [build_session("range", s, STEPS_AND_KICKS, 90.0, seed=41).takes[0] for s in (DATABASE_SUBJECT, TEST_SUBJECT)]
    uses = [range_use(t.pressure, pad_range.action_spans(t)) for t in takes]
    pooled = pooled_range_use([(t.pressure, pad_range.action_spans(t)) for t in takes])
    assert pooled.n_peaks == 2 * len(STEPS_AND_KICKS)
    assert pooled.meets(PAPER_RANGE_TARGET), pooled
    for u in uses:
        assert u.saturated_fraction < PAPER_RANGE_TARGET.max_saturated
        assert 0.6 <= u.peak_fraction <= 1.0, u
    assert uses[1].peak_fraction < uses[0].peak_fraction  # the lighter performer uses less of the range


# -- real walking --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fscan_on_pad(fscan_dir):
    return pad_range.fscan_on_pad(PAPER_PAD, fscan_dir / "FrasP01L.asf")


def test_real_walk_on_the_pad_saturates_few_sensels_and_reaches_the_top(fscan_on_pad):
    """Walking is not FootSee's repertoire, but a real walk through the pad's calibration saturates
    fewer than 1 % of its loaded sensels, while its stance peaks reach the top of the range."""
    from experiments.validate_pad import stance_runs

    force = PAPER_PAD.to_kpa(fscan_on_pad[0].frames).sum(axis=(1, 2))
    stances = [(r.start, r.stop) for r in stance_runs(force)]
    assert len(stances) == 5
    for seq in fscan_on_pad:  # every grid offset
        use = range_use(seq, stances)
        assert use.saturated_fraction < PAPER_RANGE_TARGET.max_saturated
        assert use.peak_fraction >= PAPER_RANGE_TARGET.peak_low


@pytest.fixture(scope="module")
def walk_peaks(fscan_dir, bandai_dir):
    from experiments.validate_pad import fscan_stances, simulated_stances, walk_motion

    real = fscan_stances(fscan_dir / "FrasP01L.asf")
    sim = simulated_stances(walk_motion(bandai_dir / "dataset-1_walk_normal_001.bvh"))
    return {pitch: (pad_range.regional_peaks(real, pitch), pad_range.regional_peaks(sim, pitch))
            for pitch in (None, PAPER_PAD.pitch)}


@pytest.mark.parametrize("pitch", [None, PAPER_PAD.pitch], ids=["5.08mm", "12.7mm"])
@pytest.mark.parametrize("region", ["heel", "forefoot"])
def test_simulated_walk_peaks_match_fscan_in_kpa(walk_peaks, pitch, region):
    """The simulator's kPa are real kPa to first order: the simulated barefoot walk's heel and forefoot
    peaks lie within 0.75-1.35 of one subject's in-shoe F-Scan peaks (medians over stances; F-Scan at
    12.7 mm: heel 459, forefoot 439 kPa). The band is skewed upwards because an insole lowers peak
    pressures; it catches a wrong unit or sensel area, or a body mass off by a third. Measured
    (figures/pad_range.csv): 0.97 / 1.28 at 5.08 mm, 1.11 / 1.25 at 12.7 mm."""
    real, sim = walk_peaks[pitch]
    ratio = np.median(sim[region]) / np.median(real[region])
    assert 0.75 <= ratio <= 1.35, ratio
