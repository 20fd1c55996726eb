"""Speed of the pad simulator: pad frames per second on the paper's pad, compiled against the reference.

The default data (the database and eight sessions) needs ~28 minutes of 60 Hz motion through
:func:`footsee.synth.pad_model.simulate_pad` (12 Hz, 64 x 80 sensels). This prints, in one run,
pad frames/s of the numpy reference (``engine="reference"``) and of the compiled path (the
default), their ratio, and how much of the compiled run is the motion's forward kinematics
(``Motion.fk``, which the simulator calls once per take) -- with the simulator's own rate
without it -- for a procedural motion on the common skeleton (quiet sway with knee bends and
alternating foot lifts, so both feet load, unload and roll) and, when the shared data is
present, for a Bandai kick take. Times are the best of ``repeat`` runs, wall clock and process
CPU time; on a shared machine compare the ratios, not the absolute figures.
Run: ``python benchmarks/bench_pad_model.py [seconds]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from footsee.motion import Motion  # noqa: E402
from footsee.paths import shared_path  # noqa: E402
from footsee.pressure import PAPER_PAD  # noqa: E402
from footsee.skeleton import common_skeleton  # noqa: E402
from footsee.synth.pad_model import PadModelParams, simulate_pad  # noqa: E402


def procedural_motion(seconds: float, rate: float = 60.0) -> Motion:
    """Sway, knee bends and alternating foot lifts on the common skeleton."""
    sk = common_skeleton(1.75)
    T = int(seconds * rate)
    t = np.arange(T) / rate
    rv = np.zeros((T, sk.n_joints, 3))
    bend = 0.25 * (1 - np.cos(2 * np.pi * 0.3 * t))  # knee flexion (rad)
    for side, phase in (("l", 0.0), ("r", np.pi)):
        lift = np.clip(np.sin(2 * np.pi * 0.25 * t + phase), 0, None) ** 2 * 0.6
        hip, knee, ankle = sk.index(f"hip_{side}"), sk.index(f"knee_{side}"), sk.index(f"ankle_{side}")
        rv[:, hip, 0] = -(bend + lift) / 2
        rv[:, knee, 0] = bend + lift
        rv[:, ankle, 0] = -bend / 2
    rv[:, 0, 0] = 0.03 * np.sin(2 * np.pi * 0.4 * t)  # trunk sway
    root = np.tile(sk.offsets[0], (T, 1))
    root[:, 1] -= 0.05 * bend
    root[:, 0] += 0.03 * np.sin(2 * np.pi * 0.2 * t)
    return Motion(sk, Rotation.from_rotvec(rv), root, rate, name="bench-procedural")


def _best(fn, repeat: int) -> tuple[float, float, object]:
    """Best wall and CPU seconds of ``repeat`` calls, and the last result."""
    wall, cpu, out = np.inf, np.inf, None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return wall, cpu, out


def bench(motion: Motion, label: str, repeat: int = 3) -> dict:
    """Pad frames/s of both engines on one motion, their ratio and the FK share; prints one block."""
    simulate_pad(motion[: min(motion.n_frames, 120)])  # warm-up (and the compiled kernel's load)
    params = PadModelParams()
    ref_w, ref_c, ref = _best(lambda: simulate_pad(motion, PAPER_PAD, params, rng=0, engine="reference"), repeat)
    fast_w, fast_c, fast = _best(lambda: simulate_pad(motion, PAPER_PAD, params, rng=0), repeat)
    fk_w, fk_c, _ = _best(motion.fk, repeat)
    n = len(fast)
    same = bool(np.array_equal(ref.pressure.frames, fast.pressure.frames))
    out = {"pad_frames": n, "reference_fps": n / ref_w, "compiled_fps": n / fast_w, "ratio": ref_w / fast_w,
           "reference_cpu_fps": n / ref_c, "compiled_cpu_fps": n / fast_c, "fk_share": fk_c / fast_c,
           "compiled_without_fk_cpu_fps": n / max(fast_c - fk_c, 1e-9), "identical_frames": same}
    print(f"{label}: {motion.n_frames} motion frames at {motion.rate:g} Hz -> {n} pad frames")
    print(f"  reference {out['reference_fps']:,.0f} pad frames/s (cpu {out['reference_cpu_fps']:,.0f}); "
          f"compiled {out['compiled_fps']:,.0f} (cpu {out['compiled_cpu_fps']:,.0f}); "
          f"ratio {out['ratio']:.1f}x wall, {ref_c / fast_c:.1f}x cpu; identical frames: {same}")
    print(f"  of the compiled run, Motion.fk takes {100 * out['fk_share']:.0f} % (cpu); the simulator without it: "
          f"{out['compiled_without_fk_cpu_fps']:,.0f} pad frames/s (cpu); 40 min of 60 Hz motion: "
          f"~{40 * 60 * 12 / out['compiled_fps']:.0f} s compiled, ~{40 * 60 * 12 / out['reference_fps']:.0f} s reference")
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    seconds = float(argv[0]) if argv else 120.0
    bench(procedural_motion(seconds), f"procedural {seconds:g} s")
    kick = shared_path("mocap", "bandai", "dataset-1_kick_normal_001.bvh")
    if kick.exists():
        from footsee.io.bvh import read_bvh
        from footsee.retarget import to_common
        m = to_common(read_bvh(kick)).resample(60.0)
        bench(m, "Bandai kick (retargeted)")
    else:
        print(f"(shared data not found at {kick}: Bandai benchmark skipped)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
