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
import time
from pathlib import Path

from .args import int_in

__all__ = ["add_mocap_arguments", "run_mocap_evaluation", "wants_mocap", "recognizer_overrides"]


def _has(parser: argparse.ArgumentParser, option: str) -> bool:
    return option in parser._option_string_actions  # noqa: SLF001 - argparse has no public query


def add_mocap_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the real-mocap options to an ``evaluate`` parser (options it already has are kept)."""
    from .evaluate import TEMPO_VARIANTS_HELP
    from .args import float_in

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
    g.add_argument("--transform", choices=("none", "quiet", "none+coplog", "quiet+coplog"), default=None,
                   help="feature transform before recognition: none (the paper's) or quiet "
                        "(per-user quiet-stance normalization), +coplog: compressed COP velocity; default none "
                        "same subject, quiet cross subject and train/test (footsee.protocols.default_transform)")
    g.add_argument("--label-neighbours", type=int_in("label_neighbours"), default=None,
                   help="score each label by the mean of its N nearest templates, 1..100 (default: 1 same "
                        "subject, 3 cross subject and train/test; footsee.protocols.default_params)")
    g.add_argument("--no-mirror", action="store_true", help="do not add mirrored takes for the missing side")
    g.add_argument("--seed", type=int_in("seed"), default=0, help="seed of the composition and pad noise (default 0)")
    g.add_argument("--workers", type=int_in("workers"), default=1,
                   help="processes for building sessions, 1..64 (default 1)")
    if not _has(parser, "--json"):
        g.add_argument("--json", type=Path, default=None, help="write the results as JSON")
    if not _has(parser, "--matcher"):
        g.add_argument("--matcher", default=None, help="hat (default), dtw or frame")
    if not _has(parser, "--tempo-variants"):
        g.add_argument("--tempo-variants", type=float_in("tempo_variants"), nargs="*", default=None,
                       metavar="RATE", help=TEMPO_VARIANTS_HELP)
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
    from .evaluate import print_evaluation

    print_evaluation(result.evaluation)
    print(f"{result.protocol}, matcher {result.matcher}, transform {result.transform.name}; "
          f"{result.seconds:.1f} s")


def _check_inputs(args: argparse.Namespace):
    """The folders and files the arguments name, checked before any work (or a UsageError)."""
    from .args import UsageError, input_dir, input_file, output_file

    mocap = getattr(args, "mocap", None)
    train_dir, test_dir = getattr(args, "train_mocap", None), getattr(args, "test_mocap", None)
    if mocap is not None and (train_dir is not None or test_dir is not None):
        raise UsageError("give either --mocap DIR or --train-mocap DIR --test-mocap DIR, not both")
    if mocap is None and (train_dir is None or test_dir is None):
        raise UsageError("--train-mocap and --test-mocap go together")
    for option, folder in (("--mocap", mocap), ("--train-mocap", train_dir), ("--test-mocap", test_dir)):
        if folder is not None:
            input_dir(folder, f"{option} folder")
    if getattr(args, "labels", None) is not None:
        input_file(args.labels, "label rules")
    if getattr(args, "json", None):
        output_file(args.json, "--json")
    return mocap, train_dir, test_dir


def run_mocap_evaluation(args: argparse.Namespace) -> int:
    """Run the evaluation the arguments ask for; returns 0, raises :class:`~footsee.cli.args.UsageError`.

    ``args`` needs ``mocap`` / ``protocol`` or ``train_mocap`` / ``test_mocap``,
    and may have ``labels``, ``transform``, ``no_mirror``, ``seed``,
    ``workers``, ``json``, ``matcher``, ``look_back``, ``look_ahead``,
    ``threshold``, ``label_neighbours``, ``tempo_variants`` (as ``footsee
    evaluate`` defines them).
    """
    from ..protocols import default_params, prepare, run_protocol, train_test
    from ..synth.mocap_labels import load_label_rules
    from ..synth.real_sessions import load_real_takes
    from .args import UsageError
    from .evaluate import write_json

    mocap, train_dir, test_dir = _check_inputs(args)
    matcher = getattr(args, "matcher", None) or "hat"
    protocol = "train-test" if mocap is None else (getattr(args, "protocol", None) or "same-subject")
    rparams = default_params(protocol).with_(matcher=matcher, **recognizer_overrides(args))
    rules = load_label_rules(getattr(args, "labels", None))
    mirror = not getattr(args, "no_mirror", False)
    seed = int(getattr(args, "seed", 0) or 0)
    workers = int(getattr(args, "workers", 1) or 1)
    transform = getattr(args, "transform", None)  # None: the protocol's default
    t0 = time.perf_counter()
    if mocap is not None:
        takes = load_real_takes(mocap, rules, mirror=mirror)
        if not takes:
            raise UsageError(f"no labelled takes below {mocap}")
        result = run_protocol(protocol, prepare(takes, seed=seed, workers=workers), matcher, transform, rparams)
    else:
        train = load_real_takes(train_dir, rules, mirror=mirror)
        test = load_real_takes(test_dir, rules, mirror=mirror)
        if not train or not test:
            raise UsageError(f"no labelled takes below {train_dir if not train else test_dir}")
        result = train_test(prepare(train, seed=seed, workers=workers),
                            prepare(test, seed=seed, workers=workers), matcher, transform, rparams)
    _print(result)
    out = result.to_dict()
    out["params"]["total_seconds"] = round(time.perf_counter() - t0, 3)
    out["params"]["mirror"] = mirror
    out["params"]["seed"] = seed
    if getattr(args, "json", None):
        write_json(Path(args.json), out)
    return 0
