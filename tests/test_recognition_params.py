"""RecognitionParams: its groups, flat names, JSON round trip and the paper's preset (§5)."""

from __future__ import annotations

import dataclasses
import json

import pytest

from footsee.errors import ValidationError
from footsee.features import FeatureParams
from footsee.recognition import (ActivityParams, LabelParams, MonitorParams, OnsetParams, RecognitionParams,
                                 WarpParams)
from footsee.recognition.params import MODEL_FIELDS

GROUPS = {"activity": ActivityParams, "onset": OnsetParams, "label": LabelParams, "monitor": MonitorParams,
          "warp": WarpParams}


def test_every_flat_name_is_in_exactly_one_group():
    names = [f.name for cls in GROUPS.values() for f in dataclasses.fields(cls)]
    assert len(names) == len(set(names)) == 33
    assert RecognitionParams.field_names() == tuple(names)
    assert set(MODEL_FIELDS) <= set(names)
    assert "force_first_template" not in names  # no test hooks among the settings


def test_flat_reads_and_with_route_to_the_group():
    p = RecognitionParams()
    for g, cls in GROUPS.items():
        for f in dataclasses.fields(cls):
            assert getattr(p, f.name) == getattr(getattr(p, g), f.name)
    q = p.with_(look_ahead=4, matcher="dtw", refractory_frames=0, warp_steps=9, end_hold=2)
    assert (q.onset.look_ahead, q.label.matcher, q.activity.refractory_frames, q.warp.warp_steps,
            q.monitor.end_hold) == (4, "dtw", 0, 9, 2)
    # only the named settings changed; the original is untouched (frozen)
    assert q.with_(look_ahead=10, matcher="hat", refractory_frames=3, warp_steps=29, end_hold=10) == p
    assert p.look_ahead == 10
    # a whole group at once
    assert p.with_(onset=OnsetParams(look_back=3)).onset == OnsetParams(look_back=3)


def test_unknown_and_bad_settings_are_one_line_errors():
    with pytest.raises(ValidationError, match="no setting 'lookahead'"):
        RecognitionParams().with_(lookahead=4)
    with pytest.raises(AttributeError):
        RecognitionParams().lookahead  # noqa: B018
    with pytest.raises(ValidationError, match="onset: look_back"):
        RecognitionParams().with_(look_back=-1)
    with pytest.raises(ValidationError, match="must be a OnsetParams"):
        RecognitionParams(onset=ActivityParams())
    with pytest.raises(TypeError):  # flat names are not constructor arguments
        RecognitionParams(look_ahead=4)


@pytest.mark.parametrize("p", [RecognitionParams(), RecognitionParams.paper(),
                               RecognitionParams().with_(activity_threshold=12.5, dtw_window=3, tempo_variants=(0.9,),
                                                         onset_shifts=(-1, 2), cop_dims=(2, 5))],
                         ids=["defaults", "paper", "changed"])
def test_to_dict_from_dict_round_trip_through_json(p):
    d = json.loads(json.dumps(p.to_dict()))
    assert list(d) == list(RecognitionParams.field_names())
    assert RecognitionParams.from_dict(d) == p


def test_from_dict_of_an_evaluations_params():
    d = {**RecognitionParams.paper().to_dict(), "total_seconds": 3.2, "protocol": "same-subject"}
    with pytest.raises(ValidationError, match="total_seconds"):
        RecognitionParams.from_dict(d)
    assert RecognitionParams.from_dict(d, strict=False) == RecognitionParams.paper()
    assert RecognitionParams.from_dict({"look_ahead": 4}) == RecognitionParams().with_(look_ahead=4)


def test_derived_settings():
    p = RecognitionParams()
    assert p.window_length == 17 and p.defers and p.aligned_search
    paper = RecognitionParams.paper()
    assert not paper.defers and not paper.aligned_search


def test_paper_preset_is_literal_where_the_paper_says_how():
    p = RecognitionParams.paper()
    assert (p.look_back, p.look_ahead) == (6, 10)                     # l = 6, k = 10
    assert p.onset_shifts == (0, 0) and p.max_defer == 0 and p.commit_ratio == 1.0  # one window, at once
    assert p.tempo_variants == ()                                     # the recorded takes only
    assert p.matcher == "hat" and p.label_neighbours == 1 and not p.cop_prefilter  # nearest template, eq. 2
    assert p.normalizer == "frame"                                    # D / (s_i + s_i') per frame
    assert p.research_positions == "onset"                            # a new search of the onset templates
    assert p.refractory_frames == 0
    assert p.activity_quantile == 0.999 and p.activity_threshold is None
    # the readings where the paper is silent: a floor that keeps eq. 1 finite, a mismatch threshold
    assert p.quiet_variance_floor == 1e-4 and p.mismatch_threshold == 0.02
    assert RecognitionParams.paper() == p  # one definition


def test_feature_paper_preset():
    f = FeatureParams.paper()
    assert (f.segmentation, f.left_right) == ("box", "facing")
    assert not f.load_features and not f.offset_features and f.n_features == 10
    assert (f.hu_source, f.hu_scaling) == ("pressure", "raw")


def test_the_package_keeps_the_names_of_the_former_module():
    import footsee.recognition as R

    former = ["RecognitionParams", "LabelledFeatures", "QuietModel", "OnsetTemplate", "RecognitionModel", "Event",
              "RecognizerState", "EVENT_KINDS", "DECISION_KINDS", "mahalanobis_sq", "database_variance",
              "activity_threshold", "quiet_model", "activity_score", "hat_weights", "label_scores", "feature_window",
              "feature_windows", "window_distance", "quiet_template", "onset_frame", "onset_templates",
              "tempo_variant", "build_model", "initial_state", "step", "finish", "recognize"]
    assert set(former) <= set(R.__all__)
    assert all(hasattr(R, n) for n in R.__all__)
