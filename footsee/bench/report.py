"""The whole benchmark report of ``footsee bench``: every figure, each beside its reference, as one dict.

:func:`run_benchmarks` returns the JSON object ``footsee bench --json`` writes::

    {"features_batch_fps", "features_stream_fps", "controller_ms": {"median", "p99"},
     "recognizer_ms": {"1x": {"median", "p99"}, "10x": {...}, "100x": {...}}, "pad_sim_fps",
     "recognize_peak_mb": {"minutes", "peak"}, "sweep_speedup_2_workers", "references": {...}, "notes": [...]}

``references`` holds the naive paths' figures measured in the same run and the
ratios (features: the numpy reference; pad simulator: its numpy engine;
controller: the frozen first controller where importable); a figure that
could not be measured is ``None`` with the reason in ``notes``.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["BenchSettings", "run_benchmarks", "summary_lines"]


@dataclass(frozen=True)
class BenchSettings:
    """What the benchmark runs on: data lengths and which figures to take.

    ``feature_frames``: default-session pad frames for the feature figures;
    ``controller_seconds``: pad time through the controller; ``recognizer_seconds``:
    pad time through the recognizer per database size, ``factors`` the sizes;
    ``pad_seconds``: database motion through the pad simulator;
    ``memory_minutes``: the long recording of ``footsee recognize`` (0: skip);
    ``sweep``: time the sweep with 1 and 2 workers.
    """

    feature_frames: int = 1200
    controller_seconds: float = 60.0
    recognizer_seconds: float = 60.0
    factors: tuple = (1, 10, 100)
    pad_seconds: float = 30.0
    memory_minutes: float = 10.0
    sweep: bool = True
    repeat: int = 3


def _features(sessions, s: BenchSettings, out: dict) -> None:
    from .features import feature_throughput

    pad = sessions[0].takes[0].pressure
    r = feature_throughput(pad.frames[: s.feature_frames], pad.spec, repeat=s.repeat)
    best = r["kernel"] or r["reference"]
    out["features_batch_fps"] = best["batch"]
    out["features_stream_fps"] = best["stream"]
    out["references"]["features"] = r


def _pad_sim(db, s: BenchSettings, out: dict) -> None:
    from .pad_sim import pad_sim_throughput

    take = max(db.takes, key=lambda t: t.motion.n_frames)
    m = take.motion
    r = pad_sim_throughput(m[: min(m.n_frames, int(s.pad_seconds * m.rate))], repeat=max(1, s.repeat - 1))
    out["pad_sim_fps"] = r["compiled_fps"]
    out["references"]["pad_sim"] = r


def _controller(db, sessions, s: BenchSettings, out: dict) -> None:
    from ..pipeline import model_from_database
    from .controller import controller_cost

    pad = sessions[0].takes[0].pressure
    frames = pad.frames[: int(s.controller_seconds * pad.spec.rate)]
    r = controller_cost(db, model_from_database(db), frames)
    out["controller_ms"] = {k: r["controller"][k] for k in ("median", "p99")}
    out["references"]["controller"] = r
    if r["reference"] is None:
        out["notes"].append(f"controller: {r['reference_note']}")


def _recognizer(db, sessions, s: BenchSettings, out: dict) -> None:
    from ..pipeline import labelled_features, model_from_database, take_features
    from .recognizer import recognizer_cost

    model = model_from_database(db)  # the features and per-user normalization the controller uses
    takes = [labelled_features(t, model.features, normalization=model.normalization) for t in db.takes]
    take = sessions[0].takes[0]
    n = int(s.recognizer_seconds * take.pressure.spec.rate)
    stream = model.vectors(take_features(take, model.features))[:n]
    r = recognizer_cost(takes, stream, s.factors)
    out["recognizer_ms"] = {k: {"median": v["median"], "p99": v["p99"]} for k, v in r.items()}
    out["references"]["recognizer"] = r


def _memory(s: BenchSettings, out: dict) -> None:
    from ..synth.sessions import ensure_default, load_database
    from .memory import long_recording, recognize_peak

    paths = ensure_default(progress=False)
    sessions = [load_database(paths[f"session_{n}"]) for n in range(1, 5)]
    rec = long_recording(sessions, s.memory_minutes)
    del sessions
    r = recognize_peak(paths["db"], rec)
    out["recognize_peak_mb"] = {"minutes": r["minutes"], "peak": r["peak"]}
    out["references"]["recognize_peak"] = r


def _sweep(s: BenchSettings, out: dict) -> None:
    try:
        from ..sweep.speed import sweep_speedup
    except ImportError:
        out["sweep_speedup_2_workers"] = None
        out["notes"].append("sweep: footsee.sweep is not available in this build")
        return
    r = sweep_speedup()
    out["sweep_speedup_2_workers"] = r["speedup"]
    out["references"]["sweep"] = r


def run_benchmarks(settings: BenchSettings | None = None, progress=None) -> dict:
    """Every figure of the report (module docstring); ``progress(name)`` is called before each stage."""
    from ..synth.sessions import load_default

    s = settings or BenchSettings()
    say = progress or (lambda name: None)
    out: dict = {"features_batch_fps": None, "features_stream_fps": None, "controller_ms": None,
                 "recognizer_ms": None, "pad_sim_fps": None, "recognize_peak_mb": None,
                 "sweep_speedup_2_workers": None, "references": {}, "notes": [],
                 "settings": {k: (list(v) if isinstance(v, tuple) else v) for k, v in s.__dict__.items()}}
    db, sessions = load_default()
    stages = [("features", lambda: _features(sessions, s, out)), ("pad simulator", lambda: _pad_sim(db, s, out)),
              ("controller", lambda: _controller(db, sessions, s, out)),
              ("recognizer", lambda: _recognizer(db, sessions, s, out))]
    if s.memory_minutes > 0:
        stages.append(("recognize peak memory", lambda: _memory(s, out)))
    else:
        out["notes"].append("recognize_peak_mb: skipped (memory_minutes = 0)")
    if s.sweep:
        stages.append(("sweep", lambda: _sweep(s, out)))
    for name, fn in stages:
        say(name)
        fn()
    return out


def _f(v, fmt: str) -> str:
    return "n/a" if v is None else format(v, fmt)


def summary_lines(r: dict) -> list[str]:
    """The report as printed lines: each figure with its reference and ratio where one was taken."""
    ref = r["references"]
    lines = []
    if "features" in ref:
        f = ref["features"]
        rat = f["ratio"] or {}
        lines.append(f"features batch   {_f(r['features_batch_fps'], ',.0f')} frames/s (numpy reference "
                     f"{f['reference']['batch']:,.0f}, {_f(rat.get('batch'), '.1f')}x)")
        lines.append(f"features stream  {_f(r['features_stream_fps'], ',.0f')} frames/s (numpy reference "
                     f"{f['reference']['stream']:,.0f}, {_f(rat.get('stream'), '.1f')}x)")
    if "pad_sim" in ref:
        p = ref["pad_sim"]
        lines.append(f"pad simulator    {p['compiled_fps']:,.0f} pad frames/s (reference engine "
                     f"{p['reference_fps']:,.0f}, {p['ratio']:.1f}x; identical frames: {p['identical_frames']})")
    if "controller" in ref:
        c = ref["controller"]
        line = f"controller       {c['controller']['median']:.2f} ms median, {c['controller']['p99']:.2f} ms p99 per pad frame"
        if c["reference"] is not None:
            line += (f" (first controller {c['reference']['median']:.2f} / {c['reference']['p99']:.2f} ms, "
                     f"{c['ratio']['median']:.1f}x / {c['ratio']['p99']:.1f}x)")
        lines.append(line)
    for k, v in (ref.get("recognizer") or {}).items():
        lines.append(f"recognizer {k:5s} {v['median']:.3f} ms median, {v['p99']:.2f} ms p99 "
                     f"({v['takes']} takes, {v['templates']} templates; p99 {v['p99_over_1x']:.1f}x the 1x)")
    if r.get("recognize_peak_mb"):
        m = r["recognize_peak_mb"]
        lines.append(f"footsee recognize, {m['minutes']:.0f} min recording: peak {m['peak']:.0f} MB "
                     f"({ref['recognize_peak']['seconds']:.0f} s)")
    if r.get("sweep_speedup_2_workers") is not None:
        lines.append(f"sweep, 2 workers over 1: {r['sweep_speedup_2_workers']:.2f}x")
    lines.extend(f"note: {n}" for n in r["notes"])
    return lines
