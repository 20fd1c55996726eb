"""``footsee evaluate`` on real mocap: the same-subject and cross-subject protocols (§7).

Two ways to call it (wired into ``footsee evaluate`` by :func:`add_mocap_arguments`)::

    footsee evaluate --mocap DIR --protocol same-subject [--labels RULES] --json OUT
    footsee evaluate --mocap DIR --protocol cross-subject --json OUT
    footsee evaluate --train-mocap DIR --test-mocap DIR [--labels RULES] --json OUT

Every HDM05 AMC / BVH take below the folder(s) that a label rule matches is
composed into a session with quiet standing and put on the simulated pad
(:mod:`footsee.synth.real_sessions`); the protocol (:mod:`footsee.protocols`)
builds the databases, recognizes the test sessions and scores them. The JSON
is :meth:`footsee.evaluation.Evaluation.to_dict` (``overall``, ``by_kind``,
``by_class``, ``confusion``, ``false_alarms``, ``params`` ...; rates in [0, 1]).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

__all__ = ["add_mocap_arguments", "run_mocap_evaluation", "wants_mocap"]


def _has(parser: argparse.ArgumentParser, option: str) -> bool:
    return option in parser._option_string_actions  # noqa: SLF001 - argparse has no public query


TEMPO_VARIANTS_HELP = ("database takes also as performed RATE times as fast (default 0.8 1.25; the option "
                       "alone: the recorded takes only, as the paper)")


def add_mocap_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the real-mocap options to an ``evaluate`` parser (options it already has are kept)."""
    g = parser.add_argument_group("real mocap (instead of --db/--sessions)")
    g.add_argument("--mocap", type=Path, default=None,
                   help="folder of real takes (HDM05 AMC+ASF, BVH); run --protocol on them")
    g.add_argument("--protocol", choices=("same-subject", "cross-subject"), default="same-subject",
                   help="same-subject: leave one take out within each performer (the paper's); "
                        "cross-subject: each performer held out in turn (default same-subject)")
    g.add_argument("--train-mocap", type=Path, default=None, help="folder of training takes (the database)")
    g.add_argument("--test-mocap", type=Path, default=None, help="folder of test takes (the sessions)")
    g.add_argument("--labels", type=Path, default=None,
                   help="label rules JSON (default: the package's footsee/resources/mocap_labels.json)")
    g.add_argument("--transform", choices=tuple(k + s for k in ("none", "quiet")
                                                for s in ("", "+coplog", "+size", "+size+coplog")), default=None,
                   help="feature transform before recognition: none (the paper's) or quiet "
                        "(per-user quiet-stance normalization), +size: by the body size read off the pad, "
                        "+coplog: compressed COP velocity; default none "
                        "same subject, quiet cross subject and train/test (footsee.protocols.default_transform)")
    g.add_argument("--label-neighbours", type=int, default=None,
                   help="score each label by the mean of its N nearest templates (default: 1 same subject, "
                        "3 cross subject and train/test; footsee.protocols.default_params)")
    g.add_argument("--no-mirror", action="store_true", help="do not add mirrored takes for the missing side")
    g.add_argument("--seed", type=int, default=0, help="seed of the composition and pad noise (default 0)")
    g.add_argument("--workers", type=int, default=1, help="processes for building sessions (default 1)")
    if not _has(parser, "--json"):
        g.add_argument("--json", type=Path, default=None, help="write the results as JSON")
    if not _has(parser, "--matcher"):
        g.add_argument("--matcher", default=None, help="hat, dtw, frame or learned (default: learned cross "
                       "subject and train/test, hat same subject)")
    if not _has(parser, "--tempo-variants"):
        g.add_argument("--tempo-variants", type=float, nargs="*", default=None, metavar="RATE",
                       help=TEMPO_VARIANTS_HELP)
    return parser


def recognizer_overrides(args: argparse.Namespace) -> dict:
    """The ``RecognitionParams`` fields ``footsee evaluate``'s arguments set (only those given)."""
    kw = {}
    for a, f in (("look_back", "look_back"), ("look_ahead", "look_ahead"), ("threshold", "activity_threshold"),
                 ("label_neighbours", "label_neighbours")):
        v = getattr(args, a, None)
        if v is not None:
            kw[f] = v
    tv = getattr(args, "tempo_variants", None)
    if tv is not None:
        kw["tempo_variants"] = tuple(tv)
    return kw


def wants_mocap(args: argparse.Namespace) -> bool:
    """Whether the parsed arguments ask for a real-mocap evaluation."""
    return any(getattr(args, a, None) is not None for a in ("mocap", "train_mocap", "test_mocap"))


def _print(result) -> None:
    import pandas as pd

    ev = result.evaluation
    with pd.option_context("display.width", 200, "display.max_columns", 60, "display.max_rows", 200):
        print(ev.by_class().to_string())
        print()
        print(ev.by_kind().to_string())
    rate = float("nan") if ev.rate is None else ev.rate
    print(f"\n{result.protocol}, matcher {result.matcher}, transform {result.transform.name}: "
          f"recognition rate {rate:.3f} ({ev.n_correct}/{ev.n} actions); false alarms: {ev.false_alarms}; "
          f"{result.seconds:.1f} s")


def _learned_protocol(protocol, sessions, test, transform, rparams):
    """A real-mocap protocol with the learned label stage (:func:`footsee.learned.pipeline.evaluate_corpus_protocol`)."""
    from .errors import ValidationError
    from .learned.corpus import corpus_from_sessions
    from .learned.pipeline import evaluate_corpus_protocol
    from .protocols import FeatureTransform, ProtocolResult, default_transform

    tr = FeatureTransform.parse(transform or default_transform(protocol))
    if tr.cop != "raw":
        raise ValidationError(f"--matcher learned takes the transforms none and quiet, not {tr.name}")
    t0 = time.perf_counter()
    corpus = corpus_from_sessions(sessions)
    ev = evaluate_corpus_protocol(protocol, corpus, rparams, tr.normalization(),
                                  test=None if test is None else corpus_from_sessions(test))
    performers = tuple(sorted(set(corpus.performers) | (set() if test is None else {s.performer for s in test})))
    return ProtocolResult(protocol, "learned", tr, ev, time.perf_counter() - t0, 0, performers)


def run_mocap_evaluation(args: argparse.Namespace) -> int:
    """Run the evaluation the arguments ask for; returns the exit code (0 ok, 2 usage error).

    ``args`` needs ``mocap`` / ``protocol`` or ``train_mocap`` / ``test_mocap``,
    and may have ``labels``, ``transform``, ``no_mirror``, ``seed``,
    ``workers``, ``json``, ``matcher``, ``look_back``, ``look_ahead``,
    ``threshold``, ``label_neighbours``, ``tempo_variants`` (as ``footsee
    evaluate`` defines them).
    """
    from .errors import FootSeeError
    from .protocols import default_params, prepare, run_protocol, train_test
    from .synth.mocap_labels import load_label_rules
    from .synth.real_sessions import load_real_takes

    mocap = getattr(args, "mocap", None)
    train_dir, test_dir = getattr(args, "train_mocap", None), getattr(args, "test_mocap", None)
    if mocap is not None and (train_dir is not None or test_dir is not None):
        print("evaluate: give either --mocap DIR or --train-mocap DIR --test-mocap DIR, not both", file=sys.stderr)
        return 2
    if mocap is None and (train_dir is None or test_dir is None):
        print("evaluate: --train-mocap and --test-mocap go together", file=sys.stderr)
        return 2
    protocol = "train-test" if mocap is None else (getattr(args, "protocol", None) or "same-subject")
    from .learned.pipeline import default_matcher

    matcher = getattr(args, "matcher", None) or default_matcher(protocol)
    try:
        rparams = default_params(protocol).with_(matcher="hat" if matcher == "learned" else matcher,
                                                 **recognizer_overrides(args))
        rules = load_label_rules(getattr(args, "labels", None))
        mirror = not getattr(args, "no_mirror", False)
        seed = int(getattr(args, "seed", 0) or 0)
        workers = int(getattr(args, "workers", 1) or 1)
        transform = getattr(args, "transform", None)  # None: the protocol's default
        t0 = time.perf_counter()
        if mocap is not None:
            takes = load_real_takes(mocap, rules, mirror=mirror)
            if not takes:
                print(f"evaluate: no labelled takes below {mocap}", file=sys.stderr)
                return 2
            sessions = prepare(takes, seed=seed, workers=workers)
            if matcher == "learned":
                result = _learned_protocol(protocol, sessions, None, transform, rparams)
            else:
                result = run_protocol(protocol, sessions, matcher, transform, rparams)
        else:
            train = load_real_takes(train_dir, rules, mirror=mirror)
            test = load_real_takes(test_dir, rules, mirror=mirror)
            if not train or not test:
                print(f"evaluate: no labelled takes below {train_dir if not train else test_dir}", file=sys.stderr)
                return 2
            ptrain, ptest = prepare(train, seed=seed, workers=workers), prepare(test, seed=seed, workers=workers)
            if matcher == "learned":
                result = _learned_protocol("train-test", ptrain, ptest, transform, rparams)
            else:
                result = train_test(ptrain, ptest, matcher, transform, rparams)
    except FootSeeError as exc:
        print(f"evaluate: {exc}", file=sys.stderr)
        return 2
    _print(result)
    out = result.to_dict()
    out["params"]["total_seconds"] = round(time.perf_counter() - t0, 3)
    out["params"]["mirror"] = mirror
    out["params"]["seed"] = seed
    dest = getattr(args, "json", None)
    if dest:
        dest = Path(dest)
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_text(json.dumps(out, indent=2))
        print(f"wrote {dest}")
    return 0
