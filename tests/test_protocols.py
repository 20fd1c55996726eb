"""The same-subject and cross-subject protocols and `footsee evaluate --mocap` (footsee.protocols, footsee.cli.evaluate_mocap).

Splits are checked on stand-in sessions (no data needed): same-subject never
trains on the held-out recording (nor its mirror), cross-subject never on the
held-out performer. A tiny end-to-end run goes through the CLI function on a
few real HDM05 takes linked into a temporary folder (skipped when the shared
data is absent) and checks the JSON's shape.
"""

from __future__ import annotations

import argparse
import json
from types import SimpleNamespace

import numpy as np
import pytest

from footsee.cli import main
from footsee.cli.evaluate_mocap import add_mocap_arguments, run_mocap_evaluation, wants_mocap
from footsee.errors import ValidationError
from footsee.labels import KINDS
from footsee.protocols import FeatureTransform, cross_subject_splits, same_subject_splits
from footsee.recognition import RecognitionParams


def _fake(performer, group, mirrored=False):
    return SimpleNamespace(performer=performer, group=group, mirrored=mirrored)


@pytest.fixture
def fake_sessions():
    out = []
    for p in ("bd", "bk", "dg"):
        for g in range(3):
            out.append(_fake(p, f"{p}_take{g}"))
            if g == 0:
                out.append(_fake(p, f"{p}_take{g}", mirrored=True))  # a mirror shares its recording
    out.append(_fake("solo", "solo_take0"))  # a performer with one recording
    return out


def test_same_subject_never_trains_on_the_held_out_recording(fake_sessions):
    splits = same_subject_splits(fake_sessions)
    tested = {i for _, i in splits}
    solo = [i for i, s in enumerate(fake_sessions) if s.performer == "solo"]
    assert tested == set(range(len(fake_sessions))) - set(solo)  # nothing to train on for "solo"
    for db, i in splits:
        held = fake_sessions[i]
        assert db, "empty database"
        for j in db:
            assert fake_sessions[j].performer == held.performer
            assert fake_sessions[j].group != held.group
        # everything else of that performer is in
        same = {j for j, s in enumerate(fake_sessions) if s.performer == held.performer and s.group != held.group}
        assert set(db) == same


def test_cross_subject_never_trains_on_the_held_out_performer(fake_sessions):
    splits = cross_subject_splits(fake_sessions)
    assert len(splits) == 4
    seen = set()
    for db, test in splits:
        held = {fake_sessions[i].performer for i in test}
        assert len(held) == 1
        assert all(fake_sessions[j].performer not in held for j in db)
        assert set(db) | set(test) == set(range(len(fake_sessions)))
        seen |= held
    assert seen == {"bd", "bk", "dg", "solo"}


def test_feature_transform_parsing_and_cop_compression():
    t = FeatureTransform.parse("quiet+coplog")
    assert (t.kind, t.cop, t.name) == ("quiet", "log", "quiet+coplog")
    assert t.normalization(12.0).mode == "quiet" and t.normalization(12.0).calibration_frames == 12
    assert FeatureTransform.parse("none").normalization().mode == "none"
    with pytest.raises(ValidationError):
        FeatureTransform.parse("quiet+bogus")
    with pytest.raises(ValidationError):
        FeatureTransform("other")
    from footsee.features import extract_features

    frames = np.zeros((6, 64, 80), dtype=np.uint8)
    frames[:, 20:40, 20:28] = 50
    frames[3:, 20:40, 20:28] = 0  # the foot lifts: a COP jump
    frames[3:, 20:40, 50:58] = 60
    fs = extract_features(frames)
    out = FeatureTransform(cop="log", cop_scale=0.1)(fs)
    v, w = fs.vector[:, :2], out.vector[:, :2]
    np.testing.assert_allclose(w, np.sign(v) * np.log1p(np.abs(v) / 0.1))
    np.testing.assert_array_equal(out.vector[:, 2:], fs.vector[:, 2:])  # only the COP velocity changes


def _parser():
    p = argparse.ArgumentParser()
    p.add_argument("--json")
    p.add_argument("--matcher", default=None)
    p.add_argument("--look-back", type=int, default=6)
    p.add_argument("--look-ahead", type=int, default=10)
    p.add_argument("--threshold", type=float, default=None)
    return add_mocap_arguments(p)


def test_protocol_default_params():
    from footsee.protocols import CROSS_SUBJECT_LABEL_NEIGHBOURS, default_params

    assert default_params("same-subject") == RecognitionParams()
    assert default_params("cross-subject").label_neighbours == CROSS_SUBJECT_LABEL_NEIGHBOURS == 3
    assert default_params("train-test") == default_params("cross-subject")
    with pytest.raises(ValidationError, match="protocol"):
        default_params("leave-all-in")


def test_protocol_default_transform():
    from footsee.protocols import default_transform

    assert default_transform("same-subject") == "none"
    assert default_transform("cross-subject") == default_transform("train-test") == "quiet"
    with pytest.raises(ValidationError, match="protocol"):
        default_transform("leave-all-in")


def test_arguments_join_an_existing_evaluate_parser():
    args = _parser().parse_args(["--mocap", "x", "--protocol", "cross-subject", "--json", "o.json"])
    assert wants_mocap(args) and args.protocol == "cross-subject" and args.json == "o.json"
    assert not wants_mocap(_parser().parse_args([]))


def test_bad_combinations_are_usage_errors(tmp_path, capsys):
    for argv in (["--mocap", str(tmp_path), "--train-mocap", str(tmp_path)], ["--train-mocap", str(tmp_path)],
                 ["--mocap", str(tmp_path / "missing")]):
        assert main(["evaluate", *argv]) == 2
        err = capsys.readouterr().err
        assert err.startswith("footsee evaluate: ") and err.count("\n") == 1 and "Traceback" not in err
    assert "--mocap folder" in err and "no such folder" in err


def _link_takes(src, dst, performer, patterns, per_class):
    dst.mkdir(parents=True, exist_ok=True)
    asf = src / f"HDM_{performer}.asf"
    if not asf.exists():
        pytest.skip(f"{asf.name} not in the shared data")
    (dst / asf.name).symlink_to(asf)
    n = 0
    for pat in patterns:
        files = sorted(src.glob(f"HDM_{performer}_{pat}*.amc"))[:per_class]
        if len(files) < per_class:
            pytest.skip(f"fewer than {per_class} {pat} takes of {performer} in the shared data")
        for f in files:
            (dst / f.name).symlink_to(f)
            n += 1
    return n


def _check_json(path, n_expected):
    d = json.loads(path.read_text())
    for key in ("overall", "by_kind", "by_class", "confusion", "false_alarms", "params"):
        assert key in d
    assert d["overall"]["n"] == n_expected
    rates = [d["overall"]["rate"]] + [v["rate"] for v in d["by_kind"].values()] + \
        [v["rate"] for v in d["by_class"].values()]
    assert all(0.0 <= r <= 1.0 for r in rates)
    assert set(d["by_kind"]) <= set(KINDS)
    assert sum(v["n"] for v in d["by_class"].values()) == n_expected
    assert sum(sum(row.values()) for row in d["confusion"].values()) == n_expected
    assert isinstance(d["false_alarms"], int)
    return d


def test_tiny_same_subject_run_through_the_cli(hdm05_dir, tmp_path, capsys):
    folder = tmp_path / "mocap"
    n = _link_takes(hdm05_dir, folder, "bd", ("squat1Reps", "hopBothLegs", "kickLFront"), 2)
    out = tmp_path / "same.json"
    args = _parser().parse_args(["--mocap", str(folder), "--protocol", "same-subject", "--json", str(out)])
    assert run_mocap_evaluation(args) == 0
    d = _check_json(out, n + 2)  # the two kicks are mirrored too
    assert d["params"]["protocol"] == "same-subject" and d["params"]["matcher"] == "hat"
    assert d["params"]["transform"]["kind"] == "none"  # the protocol's default
    assert d["params"]["n_models"] == n + 2
    assert set(d["by_class"]) == {"weight-transfer/-/down", "hop/-/-", "kick/left/high", "kick/right/high"}
    assert "recognition rate" in capsys.readouterr().out


def test_tiny_cross_subject_run_through_the_cli(hdm05_dir, tmp_path):
    train, test = tmp_path / "train", tmp_path / "test"
    _link_takes(hdm05_dir, train, "bd", ("squat1Reps", "hopBothLegs"), 2)
    n = _link_takes(hdm05_dir, test, "bk", ("squat1Reps", "hopBothLegs"), 2)
    out = tmp_path / "cross.json"
    args = _parser().parse_args(["--train-mocap", str(train), "--test-mocap", str(test), "--matcher", "frame",
                                 "--transform", "quiet", "--json", str(out)])
    assert run_mocap_evaluation(args) == 0
    d = _check_json(out, n)
    assert d["params"]["train_performers"] == ["bd"] and d["params"]["test_performers"] == ["bk"]
    assert d["params"]["matcher"] == "frame" and d["params"]["transform"]["kind"] == "quiet"
    assert d["params"]["label_neighbours"] == 3  # the database's performer is not the user's
    assert d["params"]["tempo_variants"] == [0.8, 1.25]
    args = _parser().parse_args(["--train-mocap", str(train), "--test-mocap", str(test), "--label-neighbours", "1",
                                 "--tempo-variants", "--json", str(out)])
    assert run_mocap_evaluation(args) == 0
    p = json.loads(out.read_text())["params"]
    assert p["label_neighbours"] == 1 and p["tempo_variants"] == []
    assert p["transform"]["kind"] == "quiet"  # train/test's default: the users are not the database's
