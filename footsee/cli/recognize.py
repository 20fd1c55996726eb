"""``footsee recognize``: an offline run of the online loop over a pad recording.

::

    footsee recognize --db DB.fsdb RECORDING --out avatar.bvh [--log decisions.csv]

``RECORDING`` is a footsee pad file (``*.npz``, :func:`footsee.io.padfile.load_pad_recording`)
or a database file (``*.fsdb``) whose first take is the recording; such a take
carries its labelled segments, and the command then prints the recognition
rate, counted as ``footsee evaluate`` counts it (:func:`footsee.evaluation.score_session`),
and adds the truth beside every decision of the log. The recognition model is
built from the database's own pad features with the per-user normalization
(:func:`footsee.pipeline.model_from_database`; ``--raw-features``: the paper's
raw features, :func:`footsee.controller.model_from_database`); the controller
(:func:`footsee.controller.step`) drives the avatar frame by frame with the
paper's fixed latency, and the avatar's 60 Hz motion is written as BVH (opens
in Blender) and the decision log as CSV.

Memory does not grow with the recording: a pad file is read in chunks of
1,024 frames (:class:`footsee.io.padfile.PadStream`), each frame goes through
the controller's streaming step, the avatar's frames go to the BVH in batches
as they are produced (:class:`footsee.io.bvh.spool.BvhSpoolWriter`: spooled,
the file replaced atomically at the end) and the decisions to the log as they
are made (an atomic write streamed). The result is what the batch run
(:func:`footsee.controller.run`) gives: same frames, same decisions.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .args import int_in

__all__ = ["NAME", "add_arguments", "run", "load_recording", "decision_log"]

NAME = "recognize"
#: Pad frames read from the recording at a time (5 MB of the paper's pad).
CHUNK_FRAMES = 1024
HELP = "drive the avatar from a pad recording (offline online loop)"
DESCRIPTION = """\
Run the online controller over a pad recording: pad frames in at the pad rate, the avatar's
motion out at 60 Hz with the paper's fixed latency, written as BVH; optionally the decision
log as CSV. A recording saved as a database file (.fsdb, its first take) carries labels:
the command then prints the recognition rate as 'footsee evaluate' counts it, and the log
gets the truth beside each decision. --look-ahead is 0..60 pad frames (default 10)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("recording", type=Path,
                        help="pad recording (.npz footsee pad file, or .fsdb: its first take, with labels)")
    parser.add_argument("--db", type=Path, required=True, help="the motion database (.fsdb)")
    parser.add_argument("--out", type=Path, required=True, help="avatar motion to write (.bvh; the folder must exist)")
    parser.add_argument("--log", type=Path, default=None, help="decision log to write (.csv; the folder must exist)")
    parser.add_argument("--look-ahead", type=int_in("look_ahead"), default=None,
                        help="recognizer look-ahead k in pad frames, 0..60 (default 10)")
    parser.add_argument("--no-ik", action="store_true", help="switch the pressure-driven IK off")
    parser.add_argument("--no-contacts", action="store_true", help="switch foot-contact keeping off")
    parser.add_argument("--raw-features", action="store_true",
                        help="recognize on the paper's raw features (no per-user normalization)")


class _Recording:
    """A recording opened for ``footsee recognize``: its pad spec, frame count, labelled segments and chunks.

    A pad file streams its frames in chunks (:class:`~footsee.io.padfile.PadStream`:
    memory holds one chunk); a database file's first take is loaded whole
    (a database file holds its takes whole).
    """

    def __init__(self, spec, n_frames: int, segments, chunks, close=lambda: None) -> None:
        self.spec, self.n_frames, self.segments = spec, n_frames, tuple(segments)
        self._chunks, self._close = chunks, close

    def chunks(self, size: int = 1024):
        return self._chunks(size)

    def __enter__(self) -> "_Recording":
        return self

    def __exit__(self, *exc) -> None:
        self._close()


def _first_take(path: Path):
    from ..database import load_database
    from .args import UsageError

    db = load_database(path)
    if len(db) == 0:
        raise UsageError(f"recording {path}: the file holds no takes")
    return db.takes[0]


def open_recording(path: Path) -> _Recording:
    """The recording at ``path`` opened for streaming (a pad file) or loaded (a database file's first take).

    Raises :class:`~footsee.cli.args.UsageError` naming the recording for a
    missing, empty or malformed file.
    """
    from ..errors import FormatError
    from ..io.padfile import open_pad_stream
    from .args import input_file, named_input_error

    path = input_file(path, "recording")
    try:
        if path.suffix.lower() == ".fsdb":
            take = _first_take(path)
            seq = take.pressure

            def whole(size: int):
                for a in range(0, len(seq), size):
                    yield seq.frames[a:a + size], seq.timestamps[a:a + size]

            return _Recording(seq.spec, len(seq), take.segments, whole)
        stream = open_pad_stream(path)
    except FormatError as exc:
        raise named_input_error("recording", exc) from None

    def chunks(size: int):
        try:
            yield from stream.chunks(size)
        except FormatError as exc:
            raise named_input_error("recording", exc) from None

    return _Recording(stream.spec, stream.n_frames, (), chunks, stream.close)


def load_recording(path: Path):
    """``(pressure, segments)`` of ``path``: a pad file (.npz, no segments) or a database file's first take.

    Raises :class:`~footsee.cli.args.UsageError` naming the recording for a
    missing, empty or malformed file.
    """
    from ..errors import FormatError
    from ..io.padfile import load_pad_recording
    from .args import input_file, named_input_error

    path = input_file(path, "recording")
    try:
        if path.suffix.lower() == ".fsdb":
            take = _first_take(path)
            return take.pressure, take.segments
        return load_pad_recording(path), ()
    except FormatError as exc:
        raise named_input_error("recording", exc) from None


def decision_log(run, segments, look_back: int):
    """The controller's decision table with the truth columns of :func:`footsee.evaluation.decision_truth`."""
    import pandas as pd

    from ..evaluation import decision_truth

    table = run.decision_table()
    if not segments:
        return table
    truth = pd.DataFrame(decision_truth([d.event for d in run.decisions], segments, look_back),
                         columns=["truth", "truth_start", "truth_end", "counted", "correct"], index=table.index)
    return pd.concat([table, truth], axis=1)


def _check_paths(args: argparse.Namespace) -> None:
    from .args import distinct_paths, input_file, output_file

    input_file(args.db, "database")
    input_file(args.recording, "recording")
    output_file(args.out, "--out")
    if args.log is not None:
        output_file(args.log, "--log")
    distinct_paths({"--out": args.out, "--log": args.log}, {"--db": args.db, "the recording": args.recording})


def _report(run, n_avatar: int, n_pad: int, out: Path, segments, look_back: int) -> None:
    from ..evaluation import score_session

    print(f"{n_pad} pad frames -> {n_avatar} avatar frames at {run.rate:g} Hz "
          f"(latency {(run.look_ahead + 2) / run.pad_rate:.3f} s): {out}")
    decisions = [d for d in run.decisions if d.event.kind in ("start", "switch")]
    print(f"{len(decisions)} decisions (start or switch), {len(run.gaps)} bad or missing pad frames, "
          f"{len(run.step_fixes)} step landings corrected")
    if segments:
        score = score_session([d.event for d in run.decisions], segments, look_back=look_back)
        rate = "n/a" if score.rate is None else f"{score.rate:.3f}"
        print(f"recognition rate {rate} ({score.n_correct}/{score.n} labelled actions, counted as "
              f"'footsee evaluate' counts), {len(score.false_alarms)} false alarms")


class _Sink:
    """Where the streamed run goes: the avatar's session frames to the BVH in batches, decisions to the log."""

    def __init__(self, writer, log_fh, header: str, batch: int = 600) -> None:
        self.writer, self.log_fh, self.batch = writer, log_fh, batch
        self._q: list = []
        self._root: list = []
        self.n_frames = 0
        self.n_logged = 0
        if log_fh is not None:
            log_fh.write(header.encode())

    def frames(self, out) -> None:
        for f in out:
            if f.pad_frame >= 0:  # the pre-roll is not part of the session's motion
                self._q.append(f.quats)
                self._root.append(f.root)
        if len(self._q) >= self.batch:
            self.flush()

    def flush(self) -> None:
        import numpy as np

        if self._q:
            self.writer.write(np.stack(self._q), np.stack(self._root))
            self.n_frames += len(self._q)
            self._q, self._root = [], []

    def decisions(self, run) -> None:
        """Append the decisions made since the last call to the log (a CSV stream)."""
        from dataclasses import replace

        if self.log_fh is None or len(run.decisions) == self.n_logged:
            return
        table = replace(run, decisions=run.decisions[self.n_logged:]).decision_table()
        self.log_fh.write(table.to_csv(index=False, header=False, float_format="%.6g").encode())
        self.n_logged = len(run.decisions)


def _stream(state, recording, sink, chunk: int):
    """Every pad frame of ``recording`` through ``controller.step``, then ``finish``; frames to ``sink``."""
    from .. import controller as C

    for block, _ in recording.chunks(chunk):
        for frame in block:
            state, out = C.step(state, frame)
            sink.frames(out)
        sink.decisions(C.run_from_state(state, ()))
    state, out = C.finish(state)
    sink.frames(out)
    sink.flush()
    sink.decisions(C.run_from_state(state, ()))
    return state


def _model(db, args: argparse.Namespace):
    from .. import controller as C
    from ..recognition import RecognitionParams

    rparams = RecognitionParams() if args.look_ahead is None else RecognitionParams().with_(look_ahead=args.look_ahead)
    if args.raw_features:
        return C.model_from_database(db, rparams), rparams
    from ..pipeline import model_from_database

    return model_from_database(db, rparams), rparams


def run(args: argparse.Namespace) -> int:
    _check_paths(args)
    from contextlib import ExitStack

    from .. import controller as C
    from ..io.atomic import atomic_write
    from ..io.bvh.spool import BvhSpoolWriter
    from .evaluate import load_input_database

    db = load_input_database(args.db, "database")
    with ExitStack() as stack:
        rec = stack.enter_context(open_recording(args.recording))  # checked before the model is built
        model, rparams = _model(db, args)
        state = C.initial_state(db, model, C.ControllerParams(ik=not args.no_ik, contacts=not args.no_contacts))
        if db.spec is not None and rec.spec.shape != db.spec.shape:
            print(f"warning: the recording's pad is {rec.spec.shape}, the database's {db.spec.shape}; "
                  "every frame will be logged as a gap")
        writer = stack.enter_context(BvhSpoolWriter(args.out, state.lib.skeleton, state.lib.rate,
                                                    name=Path(args.out).stem))
        log_fh = None
        if args.log is not None and not rec.segments:  # with labels the truth needs every decision: at the end
            log_fh = stack.enter_context(atomic_write(args.log))
        sink = _Sink(writer, log_fh, C.run_from_state(state, ()).decision_table().to_csv(index=False))
        state = _stream(state, rec, sink, chunk=CHUNK_FRAMES)
        segments, n_pad = rec.segments, rec.n_frames
    run_ = C.run_from_state(state, ())
    _report(run_, sink.n_frames, n_pad, Path(args.out), segments, rparams.look_back)
    if args.log is not None:
        if segments:
            from ..io.atomic import write_text

            write_text(args.log, decision_log(run_, segments, rparams.look_back).to_csv(index=False,
                                                                                        float_format="%.6g"))
        print(f"decision log: {args.log}")
    return 0
