"""``footsee live``: the controller in real time on a pad source, the avatar written and streamed as it goes.

::

    footsee live --db DB --pad SOURCE [--out avatar.bvh] [--log decisions.csv] [--gaps gaps.csv]
                 [--duration S] [--report report.json] [--view] [--stream-port P] [--bind ADDR]

``SOURCE`` is a recording file (replayed at its real rate times ``--speed``),
``tcp://HOST:PORT`` (a pad server such as ``footsee serve-pad``) or
``serial:DEVICE[?baud=B&rows=R&cols=C&rate=HZ]`` (a microcontroller speaking
:mod:`footsee.live.serial_proto`). The loop (:func:`footsee.live.run_live`)
runs until the source ends, ``--duration`` passes or Ctrl-C; every file is
then flushed and the report written.
"""

from __future__ import annotations

import argparse
import json
import logging
import signal
import sys
import threading
from pathlib import Path

from .args import float_in, int_in

__all__ = ["NAME", "add_arguments", "run"]

NAME = "live"
HELP = "drive the avatar in real time from a pad source (replay, network, serial)"
DESCRIPTION = """\
Run the online controller against the wall clock on a pad source: 60 Hz avatar frames go out
at their due times with the paper's fixed latency ((k + 2) / rate after a pad frame began),
missing and late pad frames become logged gaps, and the timing is measured (deadline misses,
jitter, end-to-end latency, CPU). SOURCE is a recording file (.npz or .fsdb, replayed at its
real rate times --speed), tcp://HOST:PORT (footsee serve-pad) or
serial:DEVICE[?baud=B&rows=R&cols=C&rate=HZ] (docs/live.md gives the serial protocol).

Outputs, all written as the session goes: --out (BVH), --log (decisions, CSV), --gaps (gaps,
CSV), --stream-port (the avatar over TCP in the wire format, 127.0.0.1 unless --bind), --view
(a window with the pad, the avatar, the recognition and the activity score). --report writes
the figures as JSON at the end. Ctrl-C stops the session cleanly and flushes every file."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--db", type=Path, required=True, help="the motion database (.fsdb)")
    parser.add_argument("--pad", required=True, metavar="SOURCE",
                        help="recording file, tcp://HOST:PORT or serial:DEVICE[?baud=...]")
    parser.add_argument("--out", type=Path, default=None, help="avatar motion written as it goes (.bvh)")
    parser.add_argument("--log", type=Path, default=None, help="decision log written as it goes (.csv)")
    parser.add_argument("--gaps", type=Path, default=None, help="gap log written as it goes (.csv)")
    parser.add_argument("--report", type=Path, default=None, help="the session's figures, written at the end (.json)")
    parser.add_argument("--duration", type=float_in("duration"), default=None,
                        help="stop after this many seconds (default: when the source ends)")
    parser.add_argument("--speed", type=float_in("speed"), default=1.0,
                        help="replay speed of a recording file, x real time (default 1)")
    parser.add_argument("--view", action="store_true", help="open a live window (pad, avatar, recognition)")
    parser.add_argument("--stream-port", type=int_in("port"), default=None,
                        help="stream the avatar over TCP on this port (0: any free port, printed)")
    parser.add_argument("--bind", default="127.0.0.1", metavar="ADDR",
                        help="address the avatar stream listens on (default 127.0.0.1: this machine only)")
    parser.add_argument("--look-ahead", type=int_in("look_ahead"), default=None,
                        help="recognizer look-ahead k in pad frames, 0..60 (default 10)")
    parser.add_argument("--raw-features", action="store_true",
                        help="recognize on the paper's raw features (no per-user normalization)")
    parser.add_argument("--no-ik", action="store_true", help="switch the pressure-driven IK off")
    parser.add_argument("--no-contacts", action="store_true", help="switch foot-contact keeping off")
    parser.add_argument("--realtime", action="store_true",
                        help="run the loop at real-time priority (SCHED_FIFO, else a lower nice value)")
    parser.add_argument("--verbose", action="store_true", help="log connections and every gap")


def _check_paths(args) -> None:
    from .args import distinct_paths, input_file, output_file

    input_file(args.db, "database")
    outs = {"--out": args.out, "--log": args.log, "--gaps": args.gaps, "--report": args.report}
    for opt, p in outs.items():
        if p is not None:
            output_file(p, opt)
    ins = {"--db": args.db}
    if not str(args.pad).startswith(("tcp://", "serial:")):
        input_file(Path(args.pad), "--pad recording")
        ins["the --pad recording"] = Path(args.pad)
    distinct_paths(outs, ins)


def _model(args, db):
    from .. import controller as C
    from ..recognition import RecognitionParams

    rparams = RecognitionParams() if args.look_ahead is None else RecognitionParams().with_(look_ahead=args.look_ahead)
    if args.raw_features:
        return C.model_from_database(db, rparams)
    from ..pipeline import model_from_database

    return model_from_database(db, rparams)


def _sinks(args):
    from ..live import sinks as K

    out = []
    if args.out is not None:
        out.append(K.BvhSink(args.out))
    if args.log is not None:
        out.append(K.TableSink(args.log, "decisions"))
    if args.gaps is not None:
        out.append(K.TableSink(args.gaps, "gaps"))
    stream = None
    if args.stream_port is not None:
        stream = K.AvatarStreamSink(args.bind, args.stream_port, on_listen=lambda a: print(
            f"avatar stream on {a[0]}:{a[1]}", flush=True))
        out.append(stream)
    view = K.SnapshotSink() if args.view else None
    if view is not None:
        out.append(view)
    return out, stream, view


def _print_summary(s: dict) -> None:
    o, lat, pad = s["output"], s["latency"], s["pad"]

    def p99(d) -> str:
        return "n/a" if d["p99"] is None else f"{d['p99']:.2f}"

    print(f"ended ({s['ended']}) after {s['wall_s']:.1f} s: {o['frames']} frames at {o['rate_hz']} Hz, "
          f"{o['deadline_misses']} deadline misses, lateness p99 {p99(o['lateness_ms'])} ms; "
          f"end-to-end latency p99 {p99(lat['end_to_end_ms'])} ms (ideal {lat['ideal_s'] * 1e3:.1f} ms)")
    print(f"pad: {pad['received']} frames received, {pad['missing']} missing, {pad['late']} late, "
          f"{sum(pad['gaps'].values())} gaps {pad['gaps'] or ''}; {s['decisions']} decisions; "
          f"CPU {100 * (s['cpu']['share_of_one_core'] or 0):.1f} % of one core")


def run(args: argparse.Namespace) -> int:
    _check_paths(args)
    from .. import controller as C
    from ..errors import ValidationError
    from ..io.atomic import write_text
    from ..live.loop import run_live
    from ..live.sources import open_source
    from .args import UsageError
    from .evaluate import load_input_database

    logging.basicConfig(format="footsee live: %(message)s", stream=sys.stderr)
    logging.getLogger("footsee.live").setLevel(logging.INFO if args.verbose else logging.WARNING)
    db = load_input_database(args.db, "database")
    model = _model(args, db)
    params = C.ControllerParams(ik=not args.no_ik, contacts=not args.no_contacts)
    sinks, _, view = _sinks(args)

    def opener():
        try:
            source = open_source(args.pad, speed=args.speed)
        except ValidationError as exc:
            raise UsageError(str(exc)) from None
        print(f"live: {source.name} ({source.spec.rows}x{source.spec.cols} at {source.spec.rate:g} Hz"
              f"{'' if source.speed == 1 else f' x {source.speed:g}'}) -> {len(sinks)} output(s); Ctrl-C stops",
              flush=True)
        return source

    if args.realtime:
        from ..live.loop import raise_priority

        print(f"priority: {raise_priority()}", flush=True)
    stop = threading.Event()
    result: dict = {}

    def session() -> None:
        result["r"] = run_live(db, model, opener, params=params, sinks=tuple(sinks), duration=args.duration, stop=stop)

    try:
        if view is None:
            session()
        else:
            from ..live.view import show_window

            worker = threading.Thread(target=session, name="footsee-live-loop")
            worker.start()
            done = threading.Event()
            threading.Thread(target=lambda: (worker.join(), done.set()), daemon=True).start()
            try:
                show_window(view, stop, done)
            finally:
                stop.set()
                worker.join()
    except KeyboardInterrupt:
        stop.set()
    finally:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not cut the flush short
        try:
            r = result.get("r")
            if r is not None and args.report is not None:
                write_text(args.report, json.dumps(r.summary, indent=1))
        finally:
            signal.signal(signal.SIGINT, previous)
    r = result.get("r")
    if r is None:
        return 130
    _print_summary(r.summary)
    return 0
