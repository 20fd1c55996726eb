"""Fig. 3: pad frames in the paper's colours with labelled feet, COP and ankles, beside the pose.

The paper's Fig. 3 shows (a) a pose, (b) its pressure image and (c) the feet
found in it: left bordered yellow, right red, the centres of pressure as dots
and the ankle estimated from pressure (cyan) next to the avatar's ankle
(blue). Here the frames come from the pad simulator
(:func:`footsee.synth.pad_model.simulate_pad`) under a procedural behaviour
or a real HDM05 take retargeted to the common skeleton; the foot labels, COP
and pressure ankles from :func:`footsee.features.extract_features`, the
avatar's ankles from the simulator's ground truth.

Also here: a real Tekscan F-Scan frame (in-shoe, 5.08 mm) beside what the
paper's 12.7 mm pad would make of it and beside a simulated stance foot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from footsee.features import FeatureSet, extract_features
from footsee.motion import Motion
from footsee.paths import shared_path
from footsee.pressure import PAPER_PAD, PadSpec, PressureField
from footsee.synth.behaviours import Behaviour, generate
from footsee.synth.pad_model import PadModelParams, PadSimulation, simulate_pad
from footsee.synth.subject import DATABASE_SUBJECT, Subject

__all__ = [
    "PadTake",
    "procedural_take",
    "simulate_take",
    "hdm05_kick",
    "pick_frames",
    "pose_at",
    "frame_marks",
    "draw_frame",
    "fig3",
    "fscan_left",
    "fscan_stance_frame",
    "fscan_comparison",
]

HDM05_KICK = "kickLFront1Reps"
FSCAN_LEFT = ("pressure", "footpress_fscan", "FrasP01L.asf")


@dataclass(frozen=True, eq=False)
class PadTake:
    """A motion with its simulated pad frames, the simulator's ground truth and the features."""

    motion: Motion
    sim: PadSimulation
    features: FeatureSet
    name: str = ""

    @property
    def spec(self) -> PadSpec:
        return self.sim.spec


def simulate_take(motion: Motion, spec: PadSpec = PAPER_PAD, seed: int = 0, name: str = "",
                  body_mass: float | None = None) -> PadTake:
    """Simulate the pad under a motion (whose rate must be a whole multiple of the pad's) and extract features.

    ``body_mass`` (kg): the performer's; None derives it from the skeleton's height."""
    sim = simulate_pad(motion, spec, PadModelParams(body_mass=body_mass), rng=np.random.default_rng(seed))
    if abs(sim.motion_rate - motion.rate) > 1e-9:
        raise ValueError(f"simulate_take: motion at {motion.rate:g} Hz is not a whole multiple of the pad's "
                         f"{spec.rate:g} Hz; resample it first")
    return PadTake(motion, sim, extract_features(sim.pressure), name or motion.name)


def procedural_take(label: str = "kick/left/middle", seed: int = 3, subject: Subject = DATABASE_SUBJECT,
                    spec: PadSpec = PAPER_PAD) -> tuple[Behaviour, PadTake]:
    """One procedural behaviour (:func:`footsee.synth.behaviours.generate`) on the pad."""
    b = generate(label, subject, np.random.default_rng(seed))
    return b, simulate_take(b.motion, spec, seed, name=label, body_mass=subject.mass)


def hdm05_kick(index: int = 0, performer: str = "bd", rate: float = 60.0) -> Motion | None:
    """A real HDM05 front kick, retargeted to the common skeleton and resampled to ``rate``.

    Returns None when the shared data folder (``footsee.paths.shared_data_dir()``) has no HDM05 takes.
    """
    folder = shared_path("mocap", "hdm05")
    if not folder.is_dir():
        return None
    from footsee.io.loader import find_takes, load_take

    refs = [r for r in find_takes(folder) if HDM05_KICK in r.path.name and r.performer == performer]
    if not refs:
        refs = [r for r in find_takes(folder) if HDM05_KICK in r.path.name]
    if not refs:
        return None
    ref = sorted(refs, key=lambda r: r.path.name)[min(index, len(refs) - 1)]
    return load_take(ref).resample(rate)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    x = np.concatenate([[0], np.asarray(mask, dtype=int), [0]])
    d = np.diff(x)
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist()))


def pick_frames(sim: PadSimulation, n: int = 3) -> list[int]:
    """Pad frames that show the foot work: double support, the last frame before a lift, single support.

    From the simulator's ground truth (a foot is down when its heel or
    forefoot touches): the first frame with both feet down, the last
    double-support frame before the longest single-support run (typically one
    heel already off), and the middle of that run. Without single support the
    most lopsided load share stands in for it; missing picks are filled with
    evenly spaced frames.
    """
    T = len(sim)
    if T <= n:
        return list(range(T))
    down = np.asarray(sim.heel_contact) | np.asarray(sim.forefoot_contact)
    both = down.all(axis=1)
    single = down.sum(axis=1) == 1
    first = int(np.flatnonzero(both)[0]) if both.any() else 0
    runs = _runs(single)
    if runs:
        a, b = max(runs, key=lambda ab: ab[1] - ab[0])
        mid_single = (a + b - 1) // 2
        before = np.flatnonzero(both[:a])
        pre = int(before[-1]) if before.size else max(a - 1, 0)
    else:
        share = np.asarray(sim.load_share)
        mid_single = int(np.argmax(np.abs(share[:, 0] - share[:, 1])))
        pre = (first + mid_single) // 2
    picks = sorted({first, pre, mid_single})
    extra = [int(i) for i in np.linspace(0, T - 1, n + 2)[1:-1].round()]
    while len(picks) < n and extra:
        picks = sorted(set(picks) | {extra.pop(0)})
    return picks[:n]


def pose_at(take: PadTake, i: int) -> np.ndarray:
    """World joint positions ``(J, 3)`` on the pad at the middle of pad frame ``i`` (the simulator's instant)."""
    r = take.sim.frames_per_pad
    m = min(int(i) * r + r // 2, take.motion.n_frames - 1)
    pos = take.motion[m].positions()[0]
    return take.sim.placement.apply(pos)


def _cells(spec: PadSpec, xz: np.ndarray):
    xz = np.asarray(xz, dtype=float)
    r, c = spec.world_to_cell(xz[..., 0], xz[..., 1])
    return np.stack([r, c], axis=-1)


def frame_marks(take: PadTake, i: int) -> dict:
    """The overlays of pad frame ``i`` for :func:`footsee.viz.pressure.draw_feet`, in (row, col) cells."""
    fs, sim, spec = take.features, take.sim, take.spec
    ank_p = [fs.ankle_cell[i, k] if fs.ankle_valid[i, k] else None for k in range(2)]
    avatar = _cells(spec, sim.ankle_xz[i])
    return dict(labels=fs.labels[i], cop=_cells(spec, fs.cop[i]),
                foot_cops=[_cells(spec, fs.foot_cop[i, k]) for k in range(2)],
                ankle_pressure=ank_p, ankle_avatar=[avatar[0], avatar[1]])


def _legend(ax) -> None:
    from matplotlib.lines import Line2D

    h = [Line2D([], [], color="k", marker="o", ls="none", ms=4, label="COP"),
         Line2D([], [], color=(1, 1, 0), mec="k", marker="o", ls="none", ms=4, label="left foot COP"),
         Line2D([], [], color=(1, 0, 0), mec="k", marker="o", ls="none", ms=4, label="right foot COP"),
         Line2D([], [], color=(0, 1, 1), mec="k", marker="s", ls="none", ms=4, label="ankle from pressure"),
         Line2D([], [], color=(0, 0, 1), mec="k", marker="D", ls="none", ms=4, label="avatar ankle")]
    ax.legend(handles=h, fontsize=6, loc="upper right", framealpha=0.8)


def draw_frame(ax_pressure, ax_pose, take: PadTake, i: int, legend: bool = False, view="oblique") -> None:
    """One row of Fig. 3: pad frame ``i`` with its labelled feet and marks, and the pose at that moment."""
    from footsee.viz.panels import draw_pose
    from footsee.viz.pressure import draw_feet, draw_pressure

    spec = take.spec
    frame = take.sim.pressure.frames[i]
    share = take.sim.load_share[i]
    draw_pressure(ax_pressure, frame, levels=spec.levels,
                  title=f"t = {i / spec.rate:.2f} s  load L {share[0]:.0%} / R {share[1]:.0%}")
    draw_feet(ax_pressure, **frame_marks(take, i), markersize=4)
    ax_pressure.set_xlabel("user's left  <-  columns  ->  user's right", fontsize=6)
    ax_pressure.set_ylabel("front (row 0) -> back", fontsize=6)
    if legend:
        _legend(ax_pressure)
    draw_pose(ax_pose, take.motion.skeleton, pose_at(take, i), spec, view, "stick", frame)


def fig3(take: PadTake, frames=None, title: str | None = None):
    """Fig. 3 for a take: one row per chosen pad frame, pressure with labelled feet beside the pose.

    Returns the matplotlib figure.
    """
    import matplotlib.pyplot as plt

    frames = list(pick_frames(take.sim) if frames is None else frames)
    n = len(frames)
    fig, axes = plt.subplots(n, 2, figsize=(7.0, 2.6 * n), dpi=100, squeeze=False,
                             gridspec_kw={"width_ratios": [1.3, 1.0]})
    for k, i in enumerate(frames):
        draw_frame(axes[k, 0], axes[k, 1], take, int(i), legend=(k == 0))
    fig.suptitle(title or f"pressure, labelled feet and pose: {take.name}", fontsize=10)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------
# Real F-Scan frame beside a simulated one
# ---------------------------------------------------------------------------------------
def fscan_left() -> PressureField | None:
    """The real F-Scan left-foot recording (kPa, 5.08 mm, 31.25 Hz), or None without the shared data."""
    path = shared_path(*FSCAN_LEFT)
    if not path.exists():
        return None
    from footsee.io.tekscan import read_tekscan

    return read_tekscan(path)


def fscan_stance_frame(field: PressureField) -> int:
    """The frame with the largest contact area (mid-stance: heel and forefoot both down); ties: more force."""
    v = field.loaded()
    area = (v > 0).sum(axis=(1, 2))
    force = v.sum(axis=(1, 2))
    return int(np.lexsort((force, area))[-1])


def _foot_crop(frame: np.ndarray, margin: int = 2) -> np.ndarray:
    nz = np.argwhere(frame > 0)
    if nz.size == 0:
        return frame
    (r0, c0), (r1, c1) = nz.min(axis=0), nz.max(axis=0)
    return frame[max(r0 - margin, 0):r1 + margin + 1, max(c0 - margin, 0):c1 + margin + 1]


def _draw_mm(ax, levels_img: np.ndarray, pitch: float, levels: int, title: str) -> None:
    from footsee.viz.pressure import pressure_rgba

    R, C = levels_img.shape
    mm = pitch * 1000.0
    ax.imshow(pressure_rgba(levels_img, levels), interpolation="nearest", origin="upper",
              extent=(0, C * mm, R * mm, 0))
    ax.set_title(title, fontsize=8)
    ax.set_xlabel("mm", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.set_aspect("equal")


def fscan_comparison(field: PressureField, sim_take: PadTake, sim_frame: int, foot: int, spec: PadSpec = PAPER_PAD,
                     fscan_frame: int | None = None):
    """A real F-Scan frame (native 5.08 mm, and regridded to the paper's pad) beside a simulated stance foot.

    All three in the paper's colours with the pad's calibration
    (``spec.to_levels``: ``spec.saturation_kpa`` full scale), cropped to the
    foot and drawn in millimetres on the same scale. ``foot`` (0 left, 1 right)
    selects the simulated foot by the feature labels.
    """
    import matplotlib.pyplot as plt

    from footsee.resample import field_to_sequence

    i = fscan_stance_frame(field) if fscan_frame is None else int(fscan_frame)
    kpa = field.loaded()[i]
    native = spec.to_levels(kpa)
    one = PressureField(field.values[i:i + 1], field.row_pitch, field.col_pitch, spec.rate, unit=field.unit)
    on_pad = field_to_sequence(one, spec).frames[0]
    sim = sim_take.sim.pressure.frames[sim_frame]
    mask = sim_take.features.labels[sim_frame] == (foot + 1)
    sim_foot = np.where(mask, sim, 0)
    fig, axes = plt.subplots(1, 3, figsize=(7.5, 3.6), dpi=100)
    _draw_mm(axes[0], _foot_crop(native), field.row_pitch, spec.levels,
             f"F-Scan, {field.row_pitch * 1000:.2f} mm\n(real, frame {i}, peak {kpa.max():.0f} kPa)")
    _draw_mm(axes[1], _foot_crop(on_pad), spec.pitch, spec.levels,
             f"the same on the {spec.pitch * 1000:.1f} mm pad\n(area-weighted regrid)")
    side = "left" if foot == 0 else "right"
    _draw_mm(axes[2], _foot_crop(sim_foot), spec.pitch, spec.levels,
             f"simulated {side} foot, {spec.pitch * 1000:.1f} mm\n(pad frame {sim_frame}, peak "
             f"{spec.to_kpa(sim_foot).max():.0f} kPa)")
    fig.suptitle("real in-shoe pressure beside the simulated pad (paper colours, "
                 f"{spec.saturation_kpa:.0f} kPa full scale)", fontsize=9)
    fig.tight_layout()
    return fig
