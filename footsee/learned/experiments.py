"""The protocols of the learned label stage's experiments, as library code (``experiments/learned_*.py`` call these).

* :func:`hdm05_cross` -- the shared HDM05 actors, each held out in turn,
  the setting chosen by the inner leave-one-performer-out of
  :func:`footsee.learned.lopo.leave_one_performer_out`;
* :func:`hdm05_same` -- each actor's recordings in grouped folds (a take and
  its mirror together), the setting the cross-subject choice made without
  that actor;
* :func:`default_data` -- the default database as the templates, the
  classifier trained on it and on virtual performers
  (:func:`footsee.synth.augment.augment`), the setting chosen by holding
  virtual performers out; tested on the default benchmark and the paper's
  protocol, neither seen in the choice.

Corpora are cached under ``data/cache`` (:func:`footsee.learned.corpus.cached_corpus`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable, Sequence

import numpy as np

from ..errors import ValidationError
from ..normalization import NormalizationParams
from ..protocols import default_params
from ..recognition import RecognitionParams
from .corpus import Corpus, cached_corpus, default_corpus, mocap_corpus
from .lopo import choose, fit, kind_rate, leave_one_performer_out, run
from .stage import LearnedParams

__all__ = ["CANDIDATES", "hdm05_corpus", "default_corpora", "hdm05_cross", "hdm05_same", "default_data",
           "grouped_folds", "run_protocols", "LOOK_AHEADS", "latency_curve", "ENROL_WEIGHTS", "enrolment",
           "COMPARED", "candidate_table"]

#: The settings the inner leave-one-performer-out chooses among.
CANDIDATES = {
    "extra/both": LearnedParams("extra", "both"),
    "extra/stats": LearnedParams("extra", "stats"),
    "extra/both+early0.6": LearnedParams("extra", "both", commit_probability=0.6),
    "extra/both+wait+early0.6": LearnedParams("extra", "both", commit_probability=0.6, defer_until_confident=True),
}
CROSS_NORMALIZATION = NormalizationParams(mode="quiet", calibration_frames=12)
SAME_NORMALIZATION = NormalizationParams(mode="none")


def hdm05_corpus(workers: int = 2) -> Corpus:
    from ..paths import shared_path

    folder = shared_path("mocap", "hdm05")
    if not folder.is_dir():
        raise ValidationError(f"no HDM05 folder at {folder} (set FOOTSEE_SHARED_DATA)")
    return cached_corpus("hdm05_seed0", lambda: mocap_corpus(folder, workers=workers))


def default_corpora(n_virtual: int = 8, workers: int = 2) -> dict[str, Corpus]:
    """``database`` (the default database), ``virtual`` (its re-simulations), ``benchmark``, ``same``, ``enrolment``."""
    from ..database import Database
    from ..synth.augment import augment
    from ..synth.sessions import load_default, load_enrolment, load_same_performer

    def _aug():
        db, _ = load_default()
        return default_corpus(augment(db, n=n_virtual, seed=0, workers=workers, include_database=False))

    def _sessions(kind):
        if kind == "benchmark":
            return default_corpus(Database(tuple(t for s in load_default()[1] for t in s.takes), name="b"),
                                  performer="test")
        if kind == "same":
            return default_corpus(Database(tuple(t for s in load_same_performer() for t in s.takes), name="s"))
        return default_corpus(load_enrolment(), performer="test")

    return {"database": cached_corpus("default_db", lambda: default_corpus(load_default()[0])),
            "virtual": cached_corpus(f"default_virtual{n_virtual}", _aug),
            **{k: cached_corpus(f"default_{k}", lambda k=k: _sessions(k)) for k in ("benchmark", "same", "enrolment")}}


def _cands(names: Sequence[str]) -> dict:
    return {n: CANDIDATES[n] for n in names}


def hdm05_cross(corpus: Corpus, candidates: Sequence[str], rparams: RecognitionParams | None = None,
                progress: Callable | None = None):
    rp = rparams or default_params("cross-subject")
    return leave_one_performer_out(corpus, _cands(candidates), rp, CROSS_NORMALIZATION,
                                   baselines={"hat": None}, progress=progress)


def grouped_folds(groups: Sequence[str], k: int = 5) -> list[np.ndarray]:
    """``k`` folds of take indices, whole groups (a recording and its mirror) dealt round-robin in sorted order."""
    g = np.asarray(groups)
    names = sorted(set(g.tolist()))
    if len(names) < 2:
        raise ValidationError("grouped_folds: needs at least two groups")
    k = min(int(k), len(names))
    fold_of = {n: i % k for i, n in enumerate(names)}
    return [np.flatnonzero(np.array([fold_of[x] == f for x in g])) for f in range(k)]


def hdm05_same(corpus: Corpus, chosen: dict[str, LearnedParams], k: int = 5,
               rparams: RecognitionParams | None = None, progress: Callable | None = None) -> dict:
    """Per performer, grouped ``k``-fold: the learned stage (its chosen setting) and the paper's matcher."""
    rp = rparams or default_params("same-subject")
    out = {}
    for p, lp in chosen.items():
        c = corpus.of([p])
        runs = {"chosen": [], "hat": []}
        for test_idx in grouped_folds(c.groups, k):
            train = c.subset(i for i in range(len(c)) if i not in set(test_idx.tolist()))
            test = c.subset(test_idx)
            for name, setting in (("chosen", lp), ("hat", None)):
                f = fit(train, rp, None if setting is None else replace(setting, commit_probability=2.0,
                                                                          defer_until_confident=False),
                        SAME_NORMALIZATION)
                runs[name].append(run(f, test, setting))
        out[p] = runs
        if progress:
            progress(f"same subject {p}: " + ", ".join(
                f"{n} {sum(e.n_correct for e in v) / sum(e.n for e in v):.3f}" for n, v in runs.items()))
    return out


def default_data(corpora: dict[str, Corpus], candidates: Sequence[str], n_inner: int = 2,
                 rparams: RecognitionParams | None = None, progress: Callable | None = None) -> dict:
    """Templates from the database, classifier from database + virtual performers; chosen on held-out virtual ones."""
    rp = rparams or RecognitionParams()
    norm = NormalizationParams()
    db, virtual = corpora["database"], corpora["virtual"]
    cands = _cands(candidates)
    vps = list(virtual.performer_names)
    if len(cands) > 1:
        table = {}
        for p in vps[:n_inner]:
            cache = {}
            for name, lp in cands.items():
                key = replace(lp, commit_probability=2.0, defer_until_confident=False)
                if key not in cache:
                    cache[key] = fit(db, rp, key, norm, extra=virtual.without([p]))
                ev = run(cache[key], virtual.of([p]), lp)
                table.setdefault(name, []).append(ev)
            if progress:
                progress(f"default inner {p}: " + ", ".join(f"{n} {v[-1].rate:.3f}" for n, v in table.items()))
        summary = {n: {"rate": sum(e.n_correct for e in v) / sum(e.n for e in v),
                       "false_alarms_per_100": 100 * sum(e.false_alarms for e in v) / sum(e.n for e in v)}
                   for n, v in table.items()}
        ok = [n for n in cands if summary[n]["false_alarms_per_100"] <= 5.0] or list(cands)
        best = max(ok, key=lambda n: summary[n]["rate"])
    else:
        best, summary = next(iter(cands)), {}
    lp = cands[best]
    fitted = {"chosen": fit(db, rp, replace(lp, commit_probability=2.0, defer_until_confident=False), norm,
                            extra=virtual),
              "learned, database only": fit(db, rp, replace(lp, commit_probability=2.0,
                                                            defer_until_confident=False), norm),
              "hat": fit(db, rp, None, norm)}
    evals = {}
    for test in ("benchmark", "same"):
        for name, f in fitted.items():
            evals[(test, name)] = run(f, corpora[test], None if f.labeller is None else lp)
            if progress:
                progress(f"default {test} {name}: {evals[(test, name)].rate:.3f} fa {evals[(test, name)].false_alarms}")
    return {"chosen": best, "inner": summary, "evaluations": evals, "fitted": fitted}


def run_protocols(protocols: Sequence[str], candidates: Sequence[str], n_virtual: int = 8,
                  progress: Callable | None = None) -> tuple[list[dict], dict]:
    """Every protocol asked for: rows of the csv and the json document."""
    rows, doc = [], {}
    chosen_by_performer = {}
    if any(p.startswith("hdm05") for p in protocols):
        corpus = hdm05_corpus()
        folds = hdm05_cross(corpus, candidates, progress=progress)
        chosen_by_performer = {f.held_out: CANDIDATES[f.chosen] for f in folds}
        if "hdm05-cross" in protocols:
            for f in folds:
                for name in f.evaluations:
                    r = f.row(name)
                    rows.append({"protocol": "hdm05-cross", **r, "chosen": f.chosen if name == "chosen" else ""})
            doc["hdm05-cross"] = {f.held_out: {"chosen": f.chosen, "inner": f.inner} for f in folds}
        if "hdm05-same" in protocols:
            same = hdm05_same(corpus, chosen_by_performer, progress=progress)
            for p, runs in same.items():
                for name, evs in runs.items():
                    n = sum(e.n for e in evs)
                    outs = [o for e in evs for o in e.outcomes]
                    fw = [o.correct for o in outs if _is_footwork(o.label)]
                    rows.append({"protocol": "hdm05-same", "held_out": p, "setting": name,
                                 "rate": sum(e.n_correct for e in evs) / n, "n": n,
                                 "footwork": float(np.mean(fw)) if fw else None,
                                 "false_alarms": sum(e.false_alarms for e in evs),
                                 "chosen": [k for k, v in CANDIDATES.items() if v == chosen_by_performer[p]][0]
                                 if name == "chosen" else ""})
    if "default" in protocols:
        res = default_data(default_corpora(n_virtual), candidates, progress=progress)
        for (test, name), ev in res["evaluations"].items():
            rows.append({"protocol": f"default {test}", "held_out": "test" if test == "benchmark" else "database",
                         "setting": name, "rate": ev.rate, "n": ev.n, "footwork": kind_rate(ev),
                         "false_alarms": ev.false_alarms, "chosen": res["chosen"] if name == "chosen" else ""})
        doc["default"] = {"chosen": res["chosen"], "inner": res["inner"]}
    return rows, doc


def _is_footwork(label: str) -> bool:
    from ..labels import kind_of

    try:
        return kind_of(label) == "footwork"
    except KeyError:
        return False


LOOK_AHEADS = (2, 4, 6, 8, 10, 16)


def latency_curve(protocols: Sequence[str], ks: Sequence[int] = LOOK_AHEADS, learned: LearnedParams | None = None,
                  n_virtual: int = 8, on_row: Callable[[dict], None] | None = None) -> list[dict]:
    """Rate and false alarms against the look-ahead ``k`` for the paper's matcher and the learned stage.

    ``protocols``: ``"hdm05-cross"`` (each actor held out), ``"default"`` (the
    default benchmark and the paper's protocol; templates from the database,
    the classifier also on ``n_virtual`` virtual performers). The learned
    setting is fixed (default :data:`footsee.learned.pipeline.DEFAULT_LEARNED`);
    the output latency is ``(k + 2) / 12`` s.
    """
    from .pipeline import DEFAULT_LEARNED

    lp = learned or DEFAULT_LEARNED
    fit_lp = replace(lp, commit_probability=2.0, defer_until_confident=False)
    rows = []

    def emit(row):
        rows.append(row)
        if on_row:
            on_row(row)

    for k in ks:
        if "hdm05-cross" in protocols:
            corpus = hdm05_corpus()
            rp = default_params("cross-subject").with_(look_ahead=int(k))
            for name, setting in (("hat", None), ("learned", fit_lp)):
                evs = [run(fit(corpus.without([p]), rp, setting, CROSS_NORMALIZATION), corpus.of([p]), lp
                           if setting else None) for p in corpus.performer_names]
                emit(_curve_row("hdm05-cross", name, k, evs))
        if "default" in protocols:
            c = default_corpora(n_virtual)
            rp = RecognitionParams().with_(look_ahead=int(k))
            norm = NormalizationParams()
            for name, setting in (("hat", None), ("learned", fit_lp)):
                f = fit(c["database"], rp, setting, norm, extra=c["virtual"] if setting else None)
                for test in ("benchmark", "same"):
                    emit(_curve_row(f"default {test}", name, k, [run(f, c[test], lp if setting else None)]))
    return rows


def _curve_row(protocol: str, name: str, k: int, evs) -> dict:
    n = sum(e.n for e in evs)
    outs = [o for e in evs for o in e.outcomes]
    fw = [o.correct for o in outs if _is_footwork(o.label)]
    delay = [o.decision_frame - o.pad_start for o in outs if o.decision_frame is not None]
    return {"protocol": protocol, "matcher": name, "look_ahead": int(k), "latency_s": round((k + 2) / 12.0, 3),
            "rate": sum(e.n_correct for e in evs) / max(n, 1), "n": n, "footwork": float(np.mean(fw)) if fw else None,
            "false_alarms": sum(e.false_alarms for e in evs),
            "decision_after_start_s": float(np.mean(delay)) / 12.0 if delay else None}


ENROL_WEIGHTS = (1.0, 5.0)


def enrolment(corpora: dict[str, Corpus], weights: Sequence[float] = ENROL_WEIGHTS, n_inner: int = 1,
              learned: LearnedParams | None = None, progress: Callable | None = None) -> dict:
    """Enrolment on the default data: the weight chosen on virtual performers, then the benchmark with it.

    Inner choice (never the test performer): a held-out virtual performer's
    first take is its enrolment, its other takes the test; the classifier
    trains on the database, the other virtual performers and that enrolment
    weighted ``w``. The chosen weight is then used with the test performer's
    own enrolment session (``corpora["enrolment"]``) on the default
    benchmark, beside zero-shot (no enrolment) and the paper's matcher.
    """
    from .pipeline import DEFAULT_LEARNED

    lp = learned or DEFAULT_LEARNED
    fit_lp = replace(lp, commit_probability=2.0, defer_until_confident=False)
    rp, norm = RecognitionParams(), NormalizationParams()
    db, virtual = corpora["database"], corpora["virtual"]
    inner: dict[float, list] = {w: [] for w in weights}
    for p in list(virtual.performer_names)[:n_inner]:
        mine = virtual.of([p])
        enrol, test = mine.subset([0]), mine.subset(range(1, len(mine)))
        for w in weights:
            f = fit(db, rp, fit_lp, norm, extra=virtual.without([p]), enrol=enrol, enrol_weight=w)
            inner[w].append(run(f, test, lp))
        if progress:
            progress(f"enrolment inner {p}: " + ", ".join(f"w={w:g} {v[-1].rate:.3f}" for w, v in inner.items()))
    table = {w: sum(e.n_correct for e in v) / max(sum(e.n for e in v), 1) for w, v in inner.items()}
    best = max(weights, key=lambda w: (table[w], -w))
    out = {"chosen_weight": best, "inner": table, "evaluations": {}}
    for name, f in (("learned + enrolment", fit(db, rp, fit_lp, norm, extra=virtual, enrol=corpora["enrolment"],
                                                 enrol_weight=best)),
                    ("learned, zero-shot", fit(db, rp, fit_lp, norm, extra=virtual)),
                    ("hat", fit(db, rp, None, norm)),
                    ("hat + enrolment templates", fit(db + corpora["enrolment"], rp, None, norm))):
        out["evaluations"][name] = run(f, corpora["benchmark"], lp if f.labeller is not None else None)
        if progress:
            progress(f"enrolment benchmark {name}: {out['evaluations'][name].rate:.3f}")
    return out


#: (classifier, summary) pairs the offline comparison measures.
COMPARED = (("extra", "both"), ("forest", "both"), ("logistic", "stats"), ("ridge", "stats"), ("hgb", "stats"),
            ("minirocket", "frames"), ("extra", "stats"), ("extra", "frames"), ("forest", "stats"))


def candidate_table(folds: Sequence[tuple[str, Sequence, Sequence, object]], compared=COMPARED,
                    ms: Sequence[int] = (0, 6, 12), spec=None, tempo: Sequence[float] = (0.8, 1.25),
                    progress: Callable | None = None, on_row: Callable[[dict], None] | None = None) -> list[dict]:
    """Offline accuracy of each candidate on test actions at their onset, ``m`` frames of deferral later.

    ``folds``: ``(name, train takes, test takes, quiet model)``; the training
    windows are :func:`footsee.learned.samples.training_samples` of the train
    takes and their ``tempo`` variants. Per candidate: the pooled accuracy at
    every ``m`` (the footwork share too), the fit time summed over folds and
    the one-window prediction time of its fast form
    (:func:`footsee.learned.compiled.compile_estimator`).
    """
    import time

    from ..recognition import tempo_variant
    from .classifiers import fit_classifier
    from .compiled import compile_estimator
    from .samples import WindowSpec, onset_samples, training_samples

    spec = spec or WindowSpec(6, 10, 12)
    prepared = []
    for name, train, test, quiet in folds:
        takes = list(train) + [tempo_variant(t, r) for r in tempo for t in train]
        groups = [t.take_id for t in train] * (1 + len(tempo))
        prepared.append((name, training_samples(takes, quiet, spec, groups=groups),
                         {m: onset_samples(test, quiet, spec, m) for m in ms}))
    rows = []
    for clf_name, summary in compared:
        hits = {m: [] for m in ms}
        fw = {m: [] for m in ms}
        t_fit, t_one = 0.0, []
        for _, tr, tests in prepared:
            t0 = time.perf_counter()
            try:
                clf = fit_classifier(tr, clf_name, summary)
            except ImportError as exc:  # minirocket needs aeon (the experiments extra)
                if progress:
                    progress(f"{clf_name}: skipped ({exc})")
                break
            t_fit += time.perf_counter() - t0
            fast = compile_estimator(clf.estimator)
            for m, ts in tests.items():
                ok = np.array(clf.predict(ts.X, ts.m)) == ts.labels
                hits[m] += ok.tolist()
                fw[m] += ok[[_is_footwork(lab) for lab in ts.labels]].tolist()
            x = ts.X[:1]
            for _ in range(20):
                t0 = time.perf_counter()
                if clf_name == "minirocket":
                    clf.proba(x, [12])
                else:
                    fast.predict_proba(clf.features(x, [12]))
                t_one.append(time.perf_counter() - t0)
        if not hits[ms[0]]:
            continue
        row = {"classifier": clf_name, "summary": summary, "fit_s": round(t_fit, 1),
               "predict_one_ms": float(np.median(t_one)) * 1e3}
        for m in ms:
            row[f"m{m}"] = float(np.mean(hits[m]))
            row[f"m{m}_footwork"] = float(np.mean(fw[m])) if fw[m] else None
        rows.append(row)
        if on_row:
            on_row(row)
        if progress:
            progress(str(row))
    return rows
