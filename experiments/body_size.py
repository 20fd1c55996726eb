"""The effect of normalizing by the body size read off the pad (footsee.body_size) on the paper's recognizer.

Beyond the paper. For each protocol, the nearest-template recognizer (hat
matcher, each protocol's default settings) with the feature vector as it is
and after the size normalization (lengths by stature, or by the base of
support), each with and without the per-user quiet-stance normalization:

* the default benchmark (default database, the other performer's four
  sessions) and the paper's protocol (the same database, its own
  performer's four sessions): :mod:`footsee.pipeline`;
* HDM05 same subject and cross subject (:mod:`footsee.protocols`), on the
  shared data (skipped where it is absent).

Writes ``figures/body_size_effect.csv`` (one row per protocol and variant:
overall rate, rate per kind, false alarms) and prints it; the measured
stature of every default-data performer goes to the console.

Run: ``python -m experiments.body_size [--workers 2] [--no-real]``
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import pandas as pd

from footsee.body_size import BodySizeParams, estimate_body_size, size_features
from footsee.labels import KINDS
from footsee.normalization import NormalizationParams
from footsee.paths import PROJECT_ROOT, shared_path
from footsee.pipeline import evaluate_sessions, model_from_database, take_features

#: name -> (per-user quiet normalization, size normalization or None)
VARIANTS = {
    "quiet": ("quiet", None),
    "quiet+size": ("quiet", BodySizeParams()),
    "quiet+size(support)": ("quiet", BodySizeParams(lengths="support")),
    "none": ("none", None),
    "none+size": ("none", BodySizeParams()),
    "none+size(support)": ("none", BodySizeParams(lengths="support")),
}


def _row(protocol: str, variant: str, ev) -> dict:
    d = ev.to_dict()
    row = {"protocol": protocol, "variant": variant, "overall": d["overall"]["rate"], "n": d["overall"]["n"]}
    for k in KINDS:
        row[k] = d["by_kind"].get(k, {}).get("rate")
    row["false_alarms"] = d["false_alarms"]
    return row


def default_data_rows() -> list[dict]:
    from footsee.synth.sessions import load_default, load_same_performer

    db, sessions = load_default()
    same = load_same_performer()
    base = {"db": [take_features(t) for t in db.takes],
            "other": [[take_features(t) for t in s.takes] for s in sessions],
            "same": [[take_features(t) for t in s.takes] for s in same]}
    for name, fss in (("database", base["db"]), ("other performer", [f[0] for f in base["other"]])):
        print(f"{name}: measured stature " + ", ".join(f"{estimate_body_size(f).stature:.3f}" for f in fss) + " m")
    rows = []
    for variant, (norm, size) in VARIANTS.items():
        def tr(fs, size=size):
            return fs if size is None else size_features(fs, size)

        model = model_from_database(db, features=[tr(f) for f in base["db"]],
                                    normalization=NormalizationParams(mode=norm))
        for protocol, key, sess in (("default benchmark", "other", sessions), ("same performer", "same", same)):
            ev = evaluate_sessions(model, sess, features=[[tr(f) for f in fl] for fl in base[key]])
            rows.append(_row(protocol, variant, ev))
            print(f"{protocol:20s} {variant:22s} rate {ev.rate:.3f}  false alarms {ev.false_alarms}", flush=True)
    return rows


def real_rows(workers: int) -> list[dict]:
    from footsee.protocols import prepare, run_protocol
    from footsee.synth.mocap_labels import load_label_rules
    from footsee.synth.real_sessions import load_real_takes

    folder = shared_path("mocap", "hdm05")
    if not folder.is_dir():
        print(f"body_size: no HDM05 folder at {folder}; real-mocap rows skipped", file=sys.stderr)
        return []
    t = time.perf_counter()
    sessions = prepare(load_real_takes(folder, load_label_rules(), mirror=True), workers=workers)
    print(f"{len(sessions)} HDM05 sessions in {time.perf_counter() - t:.0f} s", flush=True)
    rows = []
    for variant, (norm, size) in VARIANTS.items():
        sess = sessions if size is None else [replace(s, features=size_features(s.features, size)) for s in sessions]
        for protocol in ("same-subject", "cross-subject"):
            r = run_protocol(protocol, sess, "hat", norm)
            rows.append(_row(f"HDM05 {protocol}", variant, r.evaluation))
            print(f"HDM05 {protocol:14s} {variant:22s} rate {r.evaluation.rate:.3f}  "
                  f"false alarms {r.evaluation.false_alarms}", flush=True)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=PROJECT_ROOT / "figures")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-real", action="store_true", help="the default data only")
    args = ap.parse_args(argv)
    rows = default_data_rows() + ([] if args.no_real else real_rows(args.workers))
    tab = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    tab.to_csv(args.out / "body_size_effect.csv", index=False, float_format="%.3f")
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(tab.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"wrote {args.out / 'body_size_effect.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
