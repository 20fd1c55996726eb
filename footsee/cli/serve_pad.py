"""``footsee serve-pad``: a pad recording replayed as a network stream, optionally with faults.

::

    footsee serve-pad RECORDING [--port P] [--speed X] [--faults SPEC] [--bind ADDR] [--wait S]

Listens on ``ADDR:P`` (127.0.0.1:5577 by default; ``--port 0`` picks a free
port and prints it), waits for a client (``footsee live --pad tcp://...``),
then sends the recording's frames in the wire format
(:mod:`footsee.live.wire`) at their real rate times ``--speed``, each when its
interval ends, and an end record; then it exits. ``--faults`` injects drops,
late frames, NaN frames, floods, bursts and malformed records
(:mod:`footsee.live.inject` documents SPEC).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .args import float_in, int_in

__all__ = ["NAME", "add_arguments", "run"]

NAME = "serve-pad"
HELP = "replay a pad recording as a network stream (optionally with faults)"
DESCRIPTION = """\
Replay a pad recording (.npz pad file, or a .fsdb database's first take) as a pad stream
over TCP in FootSee's wire format, at its real rate times --speed, to the clients that
connect (footsee live --pad tcp://HOST:PORT). Listens on 127.0.0.1 unless --bind names
another address. Waits --wait seconds (default 60) for the first client, sends every
frame when its interval ends, then an end record, and exits.

--faults SPEC injects faults, each frame at most one, drawn with a seed:
  drop=P          the frame is not sent
  late=P[:D]      sent D s of pad time late (default 1.5 pad periods)
  nan=P           sent flagged as not a number
  flood=P         every sensel at the top level
  burst=P[:N]     sent N times at once (default 10)
  garbage=P       a malformed record instead of the frame
  seed=S          the seed (default 0)
e.g. --faults drop=0.03,late=0.02:0.2,seed=7"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("recording", type=Path, help="pad recording (.npz pad file, or .fsdb: its first take)")
    parser.add_argument("--port", type=int_in("port"), default=None,
                        help="TCP port, 0..65535 (default 5577; 0: any free port, printed)")
    parser.add_argument("--speed", type=float_in("speed"), default=1.0,
                        help="replay speed, x real time (default 1)")
    parser.add_argument("--faults", default=None, metavar="SPEC", help="faults to inject (see above)")
    parser.add_argument("--bind", default="127.0.0.1", metavar="ADDR",
                        help="address to listen on (default 127.0.0.1: this machine only)")
    parser.add_argument("--wait", type=float_in("wait"), default=60.0,
                        help="seconds to wait for the first client (default 60)")


def run(args: argparse.Namespace) -> int:
    from ..live.inject import FaultSpec
    from ..live.server import serve_recording
    from ..live.sources import DEFAULT_PORT
    from .args import UsageError
    from .recognize import load_recording

    faults = FaultSpec.parse(args.faults)
    seq, _ = load_recording(args.recording)
    port = DEFAULT_PORT if args.port is None else args.port

    def ready(address) -> None:
        print(f"serving {args.recording.name} ({len(seq)} frames at {seq.spec.rate:g} Hz x {args.speed:g}"
              f"{', faults ' + faults.text() if faults.any else ''}) on {address[0]}:{address[1]}; "
              f"waiting up to {args.wait:g} s for a client", flush=True)

    try:
        res = serve_recording(seq, args.bind, port, args.speed, faults, wait=args.wait, on_ready=ready,
                              source=args.recording.name)
    except OSError as exc:
        raise UsageError(f"cannot listen on {args.bind}:{port} ({exc.strerror or exc})") from None
    if res["timed_out"]:
        raise UsageError(f"no client connected within {args.wait:g} s")
    kinds = ", ".join(f"{k} {res[k]}" for k in ("drop", "late", "nan", "flood", "burst", "garbage") if res[k])
    print(f"sent {res['sent']} records to {res['clients']} client(s)" + (f" ({kinds})" if kinds else "")
          + (f"; {res['dropped']} dropped for slow clients" if res.get("dropped") else ""), flush=True)
    return 0
