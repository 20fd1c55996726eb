"""Feature-extraction throughput (frames/s), batch and streaming, of the compiled kernel and of the numpy
reference in the same run (paper §4.2).

Usage::

    python benchmarks/bench_features.py [--frames 1000] [--repeat 5] [--session N] [--all-params]
                                        [--cold-start] [--hu-study]

Frames: ``--frames`` synthetic walking frames (two feet swaying, lifting and
landing, sparse sensel noise), and with ``--session N`` the first ``--frames``
pad frames of default test session ``N`` (the default data under
``data/default``, built on first use). For each, the batch path
(:func:`footsee.features.extract_features`) and the streaming path (one
:func:`footsee.features.step` per frame) run with ``backend="numba"`` (the
kernel) and ``backend="numpy"`` (the reference, today's implementation),
interleaved, ``--repeat`` times; the best CPU time (``time.process_time``, so
other processes on the machine count less than in wall time) of each is
printed as frames/s, with the kernel / reference ratio, the figure that stays
stable on a loaded machine. Both backends' outputs are checked bitwise equal.

``--all-params`` repeats the kernel's figures for every segmentation,
left/right rule and Hu source. ``--cold-start`` times, in fresh processes, the
first call of the kernel compiled from nothing (an empty numba cache) and
loaded from numba's cache, beside the import of :mod:`footsee.features`.

``--hu-study`` also reruns the study behind the default Hu source and the
signed log's ``eps`` (``docs/decisions.md``): for 200 synthetic
stances, the signal-to-noise ratio of each scaled Hu moment (spread across
stances / RMS change under a nuisance) per source and ``eps``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from footsee.features import (
    DEFAULT_LOG_EPS,
    HU_SOURCES,
    LEFT_RIGHT_RULES,
    SEGMENTATIONS,
    FeatureParams,
    extract_features,
    hu_moments,
    initial_state,
    scale_hu,
    step,
)
from footsee.pressure import PadSpec

FIELDS = ("vector", "cop", "cop_valid", "labels", "foot_present", "foot_cop", "areas", "foot_force", "ankle",
          "ankle_cell", "ankle_valid", "hu_raw")


def foot_kpa(spec: PadSpec, heel_xz, side="left", toe_out=0.1, load=1.0, ss=3) -> np.ndarray:
    """A footprint's pressure (kPa), heel back at world ``heel_xz``, toes towards +z (row 0).

    Union of four ellipses (heel, lateral midfoot, forefoot, toes) carrying a base
    pressure plus heel and metatarsal peaks; sampled ``ss x ss`` per sensel.
    """
    R, C = spec.shape
    off = (np.arange(ss) + 0.5) / ss - 0.5
    rr = np.arange(R)[:, None, None, None] + off[None, None, :, None]
    cc = np.arange(C)[None, :, None, None] + off[None, None, None, :]
    x, z = spec.cell_to_world(rr, cc)
    s = 1.0 if side == "left" else -1.0  # +x is the user's left
    th = s * toe_out
    fwd = (np.sin(th), np.cos(th))
    lat = (s * np.cos(th), -s * np.sin(th))  # towards the outside of the foot
    dx, dz = x - heel_xz[0], z - heel_xz[1]
    u = dx * fwd[0] + dz * fwd[1]
    v = dx * lat[0] + dz * lat[1]

    def ell(cu, cv, au, av):
        return ((u - cu) / au) ** 2 + ((v - cv) / av) ** 2

    shape = (ell(0.045, 0.0, 0.045, 0.031) < 1) | (ell(0.11, 0.017, 0.06, 0.02) < 1) | \
            (ell(0.175, 0.0, 0.04, 0.045) < 1) | (ell(0.225, -0.008, 0.022, 0.038) < 1)
    p = 25 + 110 * np.exp(-ell(0.04, 0.0, 0.03, 0.025)) + 90 * np.exp(-ell(0.175, -0.01, 0.025, 0.03))
    return np.where(shape, p * load, 0.0).mean(axis=(2, 3))


def random_stances(spec: PadSpec, n: int, rng, two_feet_only=False, nuisance_shift=False):
    """n stances (kPa); with ``nuisance_shift`` also the same stances shifted by < 1/2 sensel."""
    out, shifted = [], []
    for _ in range(n):
        w = rng.uniform(0.05, 0.2)
        zl = rng.uniform(-0.25, 0.0)
        zr = zl + rng.uniform(-0.15, 0.15)
        share = rng.uniform(0.2, 0.8)
        mode = 0 if two_feet_only else int(rng.integers(0, 3))
        feet = []
        if mode != 1:
            feet.append(dict(heel_xz=(w, zl), side="left", toe_out=rng.uniform(0, 0.3), load=2 * share if mode == 0 else 1))
        if mode != 2:
            feet.append(dict(heel_xz=(-w, zr), side="right", toe_out=rng.uniform(0, 0.3),
                             load=2 * (1 - share) if mode == 0 else 1))
        out.append(sum(foot_kpa(spec, **f) for f in feet))
        if nuisance_shift:
            d = rng.uniform(-0.5, 0.5, 2) * spec.pitch
            g = [dict(f, heel_xz=(f["heel_xz"][0] + d[0], f["heel_xz"][1] + d[1])) for f in feet]
            shifted.append(sum(foot_kpa(spec, **f) for f in g))
    return np.array(out), (np.array(shifted) if nuisance_shift else None)


def walking_frames(spec: PadSpec, n: int, rng) -> np.ndarray:
    """n pad frames: two feet swaying, lifting and landing, with sparse sensel noise."""
    frames = np.zeros((n,) + spec.shape, dtype=np.uint8)
    cache = {}
    for t in range(n):
        key = (t % 24, int(rng.integers(0, 4)))
        if key not in cache:
            ph = 2 * np.pi * key[0] / 24
            feet = []
            if key[1] != 1:
                feet.append(dict(heel_xz=(0.11 + 0.01 * np.sin(ph), -0.15), side="left", load=1 + 0.3 * np.sin(ph), ss=1))
            if key[1] != 2:
                feet.append(dict(heel_xz=(-0.11, -0.12 + 0.02 * np.cos(ph)), side="right", load=1 - 0.3 * np.sin(ph), ss=1))
            cache[key] = spec.to_levels(sum(foot_kpa(spec, **f) for f in feet) if feet else np.zeros(spec.shape))
        f = cache[key].copy()
        noise = rng.random(spec.shape) < 0.002
        f[noise] = rng.integers(1, 40, int(noise.sum()))
        frames[t] = f
    return frames


def _batch(frames, spec, params, backend) -> float:
    t0 = time.process_time()
    extract_features(frames, spec, params, backend=backend)
    return time.process_time() - t0


def _stream(frames, spec, params, backend) -> float:
    t0 = time.process_time()
    st = initial_state(spec, params)
    for f in frames:
        st, _ = step(st, f, backend=backend)
    return time.process_time() - t0


def throughput(frames: np.ndarray, spec: PadSpec, params: FeatureParams, repeat: int,
               backends=("numba", "numpy"), stream_frames: int | None = None) -> dict:
    """Best-of-``repeat`` frames/s per backend and path, the backends interleaved in each repeat.

    Returns ``{backend: {"batch": fps, "stream": fps}}``; streaming runs over
    the first ``stream_frames`` frames (all by default).
    """
    sf = frames if stream_frames is None else frames[:stream_frames]
    for b in backends:  # warm up: compile or load the kernel, fill caches
        extract_features(frames[:4], spec, params, backend=b)
    best = {b: {"batch": np.inf, "stream": np.inf} for b in backends}
    for _ in range(repeat):
        for b in backends:
            best[b]["batch"] = min(best[b]["batch"], _batch(frames, spec, params, b))
            best[b]["stream"] = min(best[b]["stream"], _stream(sf, spec, params, b))
    return {b: {"batch": len(frames) / v["batch"], "stream": len(sf) / v["stream"]} for b, v in best.items()}


def check_equal(frames, spec, params) -> None:
    """Stop unless the kernel's features are bitwise those of the reference."""
    a = extract_features(frames, spec, params, backend="numba")
    b = extract_features(frames, spec, params, backend="numpy")
    for f in FIELDS:
        if np.asarray(getattr(a, f)).tobytes() != np.asarray(getattr(b, f)).tobytes():
            sys.exit(f"the kernel's {f} differs from the reference's with {params}")


def report(title: str, frames, spec, params, repeat: int, stream_frames: int | None) -> dict:
    check_equal(frames, spec, params)
    r = throughput(frames, spec, params, repeat, stream_frames=stream_frames)
    k, n = r["numba"], r["numpy"]
    print(f"{title}: {len(frames)} frames, bitwise equal")
    for path in ("batch", "stream"):
        print(f"  {path:6s} kernel {k[path]:9.0f} frames/s   reference {n[path]:7.0f} frames/s"
              f"   ratio {k[path] / n[path]:6.1f}x")
    return r


def cold_start() -> None:
    """The kernel's first call in fresh processes: compiled from nothing, then loaded from numba's cache."""
    code = ("import time; t0 = time.perf_counter(); import footsee.features as F; t1 = time.perf_counter();"
            "import numpy as np; F.extract_features(np.zeros((2, 64, 80), np.uint8), backend='numba');"
            "t2 = time.perf_counter(); print(f'{t1 - t0:.2f} {t2 - t1:.2f}')")
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        for label, env in (("compiled from nothing", {"NUMBA_CACHE_DIR": tmp}), ("from numba's cache", {"NUMBA_CACHE_DIR": tmp})):
            out = subprocess.run([sys.executable, "-c", code], env={**os.environ, **env}, capture_output=True,
                                 text=True, check=True).stdout.split()
            rows.append((label, float(out[0]), float(out[1])))
    print("cold start (wall time, fresh processes):")
    for label, imp, first in rows:
        print(f"  {label:22s} import footsee.features {imp:5.2f} s, first call {first:6.2f} s")


def hu_study(spec: PadSpec, rng) -> None:
    eps_grid = 10.0 ** np.arange(-12, 0)
    for title, two in (("mixed one- and two-foot stances", False), ("two-foot stances", True)):
        K, KB = random_stances(spec, 200, rng, two_feet_only=two, nuisance_shift=True)
        base = spec.to_levels(K).astype(float)
        nuis = {"sub-sensel shift": spec.to_levels(KB).astype(float), "pressure x1.1": spec.to_levels(1.1 * K).astype(float)}
        print(f"\n-- Hu study, {title} (200, paper pad); SNR = spread across stances / RMS change under the nuisance")
        for src in HU_SOURCES:
            ha = hu_moments(base, src)[:, :6]
            print(f"{src}: raw |Hu 1..6| ranges", " ".join(f"{np.abs(a).min():.0e}..{np.abs(a).max():.0e}" for a in ha.T))
            for name, img in nuis.items():
                hb = hu_moments(img, src)[:, :6]
                flips = (np.sign(ha[:, 4:6]) != np.sign(hb[:, 4:6])).mean(axis=0)
                if np.array_equal(ha, hb):
                    print(f"   {name:16s} Hu unchanged")
                    continue
                rows = []
                for eps in eps_grid:
                    sa, sb = scale_hu(ha, "signed-log", eps), scale_hu(hb, "signed-log", eps)
                    rows.append(sa.std(0) / np.sqrt(((sa - sb) ** 2).mean(0)))
                rows = np.array(rows)
                d = DEFAULT_LOG_EPS[src]
                sd = rows[np.argmin(np.abs(np.log10(eps_grid / d)))]
                print(f"   {name:16s} sign flips Hu5/Hu6 {flips[0]:.0%}/{flips[1]:.0%};"
                      f" SNR at default eps {d:.0e}: {np.array2string(sd, precision=0)};"
                      f" best eps per moment: {' '.join(f'{eps_grid[i]:.0e}' for i in rows.argmax(0))}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--stream-frames", type=int, default=300,
                    help="frames of the streaming runs (the reference streams at about 1,000 frames/s)")
    ap.add_argument("--session", type=int, default=None, help="also the frames of default test session N")
    ap.add_argument("--all-params", action="store_true")
    ap.add_argument("--cold-start", action="store_true")
    ap.add_argument("--hu-study", action="store_true")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    spec = PadSpec()
    frames = walking_frames(spec, args.frames, rng)
    print(f"feature extraction on the paper's pad {spec.rows}x{spec.cols}, best CPU time of {args.repeat}"
          f" (real time: {spec.rate:.0f} frames/s)")
    report("synthetic walking", frames, spec, FeatureParams(), args.repeat, args.stream_frames)
    if args.session is not None:
        from footsee.synth.sessions import load_default
        sess = load_default()[1][args.session - 1]
        pad = sess.takes[0].pressure
        report(f"default test session {args.session}", pad.frames[:args.frames], pad.spec, FeatureParams(),
               args.repeat, args.stream_frames)
    if args.all_params:
        print("kernel, every segmentation / left-right rule / Hu source (synthetic walking):")
        for seg in SEGMENTATIONS:
            for lr in LEFT_RIGHT_RULES:
                for src in HU_SOURCES:
                    p = FeatureParams(segmentation=seg, left_right=lr, hu_source=src)
                    check_equal(frames, spec, p)
                    r = throughput(frames, spec, p, args.repeat, backends=("numba",))["numba"]
                    print(f"  {seg:7s} {lr:10s} {src:8s} batch {r['batch']:8.0f} frames/s"
                          f"   streaming {r['stream']:8.0f} frames/s")
    if args.cold_start:
        cold_start()
    if args.hu_study:
        hu_study(spec, rng)


if __name__ == "__main__":
    main()
