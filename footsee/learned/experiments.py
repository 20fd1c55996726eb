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
           "grouped_folds", "run_protocols"]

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


def default_corpora(n_virtual: int = 16, workers: int = 2) -> dict[str, Corpus]:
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


def default_data(corpora: dict[str, Corpus], candidates: Sequence[str], n_inner: int = 3,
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


def run_protocols(protocols: Sequence[str], candidates: Sequence[str], n_virtual: int = 16,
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
