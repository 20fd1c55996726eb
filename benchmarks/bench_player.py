"""The session player's and the explorer's response times: a scrub step, a parameter change, the MP4 export.

Run as ``python benchmarks/bench_player.py [--frames N] [--scene auto|pyvista|stick]``.

On the small example (:func:`footsee.synth.sessions.small_example`, a 52 s session of 8 actions):

* **scrub step**: moving to a pad frame and producing what the widget shows
  (pad PNG, bodies PNG, timeline PNG with the cursor), first visit (rendered)
  and again (cached), medians over ``--frames`` consecutive frames;
* **parameter change**: a new activity threshold, recognition and the
  timeline (the player's synchronous part), beside the same change in the
  explorer (:class:`footsee.viz.explorer.Explorer`, its reference: both re-run
  :func:`footsee.recognition.recognize` over the session) and the avatar's
  re-drive (:func:`footsee.controller.run`, done in a worker process in the widget);
* **MP4**: seconds per exported frame at 1280 x 720.

Wall-clock medians of this machine: on a shared machine compare the ratios
printed, not the absolute figures.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def _time(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=24, help="consecutive pad frames scrubbed")
    ap.add_argument("--scene", default="auto", choices=("auto", "pyvista", "stick"))
    a = ap.parse_args(argv)

    from footsee.synth.sessions import small_example
    from footsee.viz.explorer import Explorer
    from footsee.viz.player import Player

    db, session = small_example(1)
    t_init = time.perf_counter()
    player = Player(db, session, scene=a.scene)
    t_init = time.perf_counter() - t_init
    player.pad_png(0), player.bodies_png(0), player.timeline_png()  # first render builds the scene

    def step(i):
        player.set_frame(i)
        player.pad_png(i), player.bodies_png(i), player.timeline_png()

    frames = range(100, 100 + a.frames)
    first = [_time(lambda i=i: step(i)) for i in frames]
    cached = [_time(lambda i=i: step(i)) for i in frames]
    parts = {"pad": [_time(lambda i=i: player.pad_rgb(i)) for i in frames],
             "bodies": [_time(lambda i=i: player.bodies_rgb(i)) for i in frames],
             "timeline cursor": [_time(player.timeline_png) for _ in frames]}

    explorer = Explorer(db, session)
    thresholds = [explorer.result.threshold * f for f in (1.3, 1.7, 2.2)]
    ex_change = [_time(lambda t=t: explorer.set_params(threshold=t)) for t in thresholds]
    pl_change = [_time(lambda t=t: player.set_params(threshold=t * 1.05, drive="background")) for t in thresholds]
    player.wait()
    drive = _time(lambda: player.set_params(threshold=thresholds[0] * 0.9, drive="now"))
    with tempfile.TemporaryDirectory() as tmp:
        n = 24
        mp4 = _time(lambda: player.export_mp4(Path(tmp) / "b.mp4", 100, 100 + n))

    ms = lambda xs: 1000 * float(np.median(xs))  # noqa: E731
    print(f"scene: {type(player.scene()).__name__}; player built in {t_init:.1f} s "
          f"(features, recognition, the controller over {player.n_frames} pad frames)")
    print(f"scrub step, first visit: median {ms(first):.0f} ms (pad {ms(parts['pad']):.1f} ms, bodies "
          f"{ms(parts['bodies']):.0f} ms, timeline cursor {ms(parts['timeline cursor']):.1f} ms, then PNG encoding)")
    print(f"scrub step, cached: median {ms(cached):.1f} ms ({ms(first) / max(ms(cached), 1e-9):.0f}x faster)")
    print(f"parameter change, explorer (recognize + evaluate): median {ms(ex_change):.0f} ms")
    print(f"parameter change, player (the same, synchronous part): median {ms(pl_change):.0f} ms "
          f"({ms(pl_change) / ms(ex_change):.2f} x the explorer)")
    print(f"avatar re-drive with a new setting (controller over the session, in a worker process in the widget): "
          f"{drive:.1f} s")
    print(f"MP4 export, 1280 x 720: {1000 * mp4 / n:.0f} ms per frame")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
