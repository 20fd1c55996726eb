"""Offline ceilings of recognition, beside the online recognizer (footsee.ceiling).

For each protocol -- the default benchmark (default database vs the four
sessions of the other subject), the paper's protocol on the default data (the
same database vs four sessions by its own performer) and, when the shared
data is present, HDM05 same subject (leave one recording out within each
performer) and cross subject (each performer held out) -- every test action
is classified with its labelled segment known: by its nearest database
action under the onset window with look-ahead ``k`` = 10 (the paper's), 16
and 22 frames, and under whole-segment DTW (nearest action, and each label
scored by its 3 nearest); and by two classifiers trained on the database
actions' whole-segment summaries (random forest, logistic regression:
:func:`footsee.ceiling.classifier_labels`; left out with a note without
scikit-learn; same subject they leave each recording out like the rest). The
online recognizer's rate (paper's matcher, the protocol's default
parameters: :func:`footsee.protocols.default_params`) stands beside them.
Features as the protocol's default transform:
quiet-stance normalization on the default data (the pipeline's default), the
raw feature vector on HDM05 (the CLI's default there). Same subject, the
database variance and quiet model (which place the onsets) are fitted on all
of a performer's takes, the held-out one included: slightly optimistic
against :func:`footsee.protocols.run_protocol`, which refits without it.

Writes ``figures/recognition_ceiling.csv`` (protocol, method, rate, n, the
footwork rate) and prints it.

Run: ``python -m experiments.recognition_ceiling [--no-hdm05] [--no-classifiers] [--workers 2]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from footsee.ceiling import (CLASSIFIERS, action_samples, ceiling_rates, classifier_labels, nearest_labels,
                             segment_dtw_distances, window_distances)
from footsee.labels import kind_of, register_class
from footsee.paths import PROJECT_ROOT, shared_path
from footsee.pipeline import evaluate_sessions, labelled_features, model_from_database
from footsee.recognition import LabelledFeatures, database_variance, quiet_model

LOOK_AHEADS = (10, 16, 22)
try:  # the classifier ceilings need the optional ``experiments`` extra
    import sklearn  # noqa: F401

    HAVE_SKLEARN = True
except ImportError:  # pragma: no cover - depends on the installation
    HAVE_SKLEARN = False


def _rows(protocol, true, preds_by_method, online=None):
    rows = []
    for method, pred in preds_by_method.items():
        r = ceiling_rates(true, pred, kind_of)
        rows.append({"protocol": protocol, "method": method, "rate": r["overall"]["rate"], "n": r["overall"]["n"],
                     "footwork": r["by_kind"].get("footwork", {}).get("rate")})
    if online is not None:
        bk = online.by_kind()
        rows.append({"protocol": protocol, "method": "online recognizer", "rate": online.rate, "n": online.n,
                     "footwork": bk.loc["footwork", "rate"] if "footwork" in bk.index else None})
    return rows


def _predict(test, train, var, allowed=None, groups=None, classify=None):
    """Every method's predictions for ``test``. ``allowed`` masks (test, train) pairs for the distance
    methods; ``groups`` (one per sample; ``train`` must be ``test``) makes the classifiers leave each
    group out (``None`` for a group with nothing left to train on); ``classify``
    (:func:`footsee.ceiling.classifier_labels`, or ``None``: no classifier rows) is
    ``(train, test, name) -> labels``."""
    out = {}
    labels = [s.label for s in train]
    for k in LOOK_AHEADS:
        out[f"window k={k}"] = window_distances(test, train, var, 6, k)
    out["segment dtw"] = segment_dtw_distances(test, train, var)
    preds = {m: nearest_labels(D, labels, allowed) for m, D in out.items()}
    preds["segment dtw, 3 per label"] = nearest_labels(out["segment dtw"], labels, allowed, neighbours=3)
    if classify is None:
        return preds
    if groups is not None and (train is not test or len(groups) != len(test)):
        raise ValueError("_predict: groups need train to be test and one group per sample")
    for clf in CLASSIFIERS:
        if groups is None:
            preds[f"segment summary, {clf}"] = classify(train, test, clf)
            continue
        pred = [None] * len(test)
        g = np.asarray(groups)
        for gg in sorted(set(g.tolist())):
            held = np.flatnonzero(g == gg)
            rest = [train[i] for i in np.flatnonzero(g != gg)]
            if not rest:
                continue
            for i, lab in zip(held, classify(rest, [test[i] for i in held], clf)):
                pred[i] = lab
        preds[f"segment summary, {clf}"] = pred
    return preds


def default_benchmark(classify=None) -> list[dict]:
    """The default database against the four sessions of the other performer (the default benchmark) and
    against the four of the paper's protocol (its own performer)."""
    from footsee.synth.sessions import load_default, load_same_performer

    db, other = load_default()
    model = model_from_database(db)
    quiet = model.recognition.quiet
    train = action_samples(model.recognition.takes[:model.recognition.n_recorded], quiet)  # no tempo variants
    rows = []
    for protocol, sessions in (("default benchmark (cross subject)", other),
                               ("default data, same performer (paper's protocol)", load_same_performer())):
        test_lf = [labelled_features(s.takes[0], model.features, normalization=model.normalization)
                   for s in sessions]
        test = action_samples(test_lf, quiet)
        preds = _predict(test, train, model.recognition.variance, classify=classify)
        rows += _rows(protocol, [s.label for s in test], preds, evaluate_sessions(model, sessions))
    return rows


def hdm05(workers: int, classify=None) -> list[dict]:
    from footsee.protocols import prepare, run_protocol
    from footsee.synth.real_sessions import load_real_takes

    folder = shared_path("mocap", "hdm05")
    if not folder.is_dir():
        print(f"recognition_ceiling: no HDM05 folder at {folder} (set FOOTSEE_SHARED_DATA); skipped", file=sys.stderr)
        return []
    ps = prepare(load_real_takes(folder), workers=workers)
    for s in ps:
        register_class(s.label, s.kind)
    lf = [LabelledFeatures(s.name, s.features.vector, tuple(s.take.segments)) for s in ps]
    performer = np.array([s.performer for s in ps])
    group = np.array([s.group for s in ps])
    rows = []
    # same subject: one quiet model / variance per performer's database (their other recordings)
    true, preds = [], {}
    for p in sorted(set(performer)):
        idx = np.flatnonzero(performer == p)
        var = database_variance([lf[i] for i in idx])
        quiet = quiet_model([lf[i] for i in idx], var)
        samples = action_samples([lf[i] for i in idx], quiet)
        group_of = {lf[i].take_id: group[i] for i in idx}
        g = np.array([group_of[s.take_id] for s in samples])
        allowed = g[:, None] != g[None, :]  # never the held-out recording (a take and its mirror)
        for m, pr in _predict(samples, samples, var, allowed, groups=g, classify=classify).items():
            preds.setdefault(m, []).extend(pr)
        true.extend(s.label for s in samples)
    rows += _rows("HDM05 same subject", true, preds, run_protocol("same-subject", ps, transform="none").evaluation)
    true, preds = [], {}
    for p in sorted(set(performer)):
        tr = [lf[i] for i in np.flatnonzero(performer != p)]
        te = [lf[i] for i in np.flatnonzero(performer == p)]
        var = database_variance(tr)
        quiet = quiet_model(tr, var)
        test = action_samples(te, quiet)
        for m, pr in _predict(test, action_samples(tr, quiet), var, classify=classify).items():
            preds.setdefault(m, []).extend(pr)
        true.extend(s.label for s in test)
    # like for like with the ceilings: the raw features (the protocol's default transform is "quiet")
    rows += _rows("HDM05 cross subject", true, preds, run_protocol("cross-subject", ps, transform="none").evaluation)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=PROJECT_ROOT / "figures")
    ap.add_argument("--no-hdm05", action="store_true", help="only the default benchmark")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-classifiers", action="store_true",
                    help="leave out the classifier rows (they need scikit-learn)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    classify = None if args.no_classifiers else classifier_labels
    if classify is not None and not HAVE_SKLEARN:
        print("recognition_ceiling: the classifier rows need scikit-learn (pip install 'footsee[experiments]'); "
              "install it, or pass --no-classifiers to write the table without them", file=sys.stderr)
        return 2
    rows = default_benchmark(classify)
    if not args.no_hdm05:
        rows += hdm05(args.workers, classify)
    tab = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    tab.to_csv(args.out / "recognition_ceiling.csv", index=False, float_format="%.3f")
    with pd.option_context("display.width", 200):
        print(tab.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"\nwrote {args.out / 'recognition_ceiling.csv'} ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
