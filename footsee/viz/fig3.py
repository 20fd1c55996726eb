"""Fig. 3 on any take: pad frames with labelled feet, COP and ankles beside the pose; real beside simulated.

The paper's Fig. 3 shows (a) a pose, (b) its pressure image and (c) the feet
found in it: left bordered yellow, right red, the centres of pressure as dots
and the ankle estimated from pressure (cyan) next to the avatar's ankle
(blue). :func:`fig3` draws it for any :class:`~footsee.reporting.takes.PadTake`
(a procedural behaviour or a real HDM05 take on the simulated pad): the foot
labels, COP and pressure ankles come from :func:`footsee.features.extract_features`,
the avatar's ankles from the simulator's ground truth. Every pressure image
has a colour bar in pad levels and kPa (:func:`footsee.viz.pressure.add_pressure_colorbar`),
all rows on one range chosen from their loaded sensels.

:func:`fscan_comparison` puts a real Tekscan F-Scan frame (in-shoe, 5.08 mm)
beside what the paper's 12.7 mm pad would make of it and beside a simulated
stance foot, on one colour scale.
"""

from __future__ import annotations

import numpy as np

from ..pressure import PAPER_PAD, PadSpec, PressureField
from ..reporting.takes import PadTake, fscan_stance_frame, pad_cells, pick_frames, pose_at
from .pressure import ANKLE_AVATAR_COLOR, ANKLE_PRESSURE_COLOR, FOOT_COLORS, add_pressure_colorbar, display_range

__all__ = ["frame_marks", "marks_legend", "draw_frame", "fig3", "fscan_comparison"]


def frame_marks(take: PadTake, i: int) -> dict:
    """The overlays of pad frame ``i`` for :func:`footsee.viz.pressure.draw_feet`, in (row, col) cells."""
    fs, sim, spec = take.features, take.sim, take.spec
    ank_p = [fs.ankle_cell[i, k] if fs.ankle_valid[i, k] else None for k in range(2)]
    avatar = pad_cells(spec, sim.ankle_xz[i])
    return dict(labels=fs.labels[i], cop=pad_cells(spec, fs.cop[i]),
                foot_cops=[pad_cells(spec, fs.foot_cop[i, k]) for k in range(2)],
                ankle_pressure=ank_p, ankle_avatar=[avatar[0], avatar[1]])


def marks_legend(ax, loc: str = "upper right", avatar: bool = True, fontsize: int = 6):
    """A legend naming every mark :func:`footsee.viz.pressure.draw_feet` draws; returns it."""
    from matplotlib.lines import Line2D

    h = [Line2D([], [], color=FOOT_COLORS[1], lw=1.5, label="left foot (outline)"),
         Line2D([], [], color=FOOT_COLORS[2], lw=1.5, label="right foot (outline)"),
         Line2D([], [], color="k", marker="o", ls="none", ms=4, label="COP"),
         Line2D([], [], color=FOOT_COLORS[1], mec="k", marker="o", ls="none", ms=4, label="left foot COP"),
         Line2D([], [], color=FOOT_COLORS[2], mec="k", marker="o", ls="none", ms=4, label="right foot COP"),
         Line2D([], [], color=ANKLE_PRESSURE_COLOR, mec="k", marker="s", ls="none", ms=4,
                label="ankle from pressure")]
    if avatar:
        h.append(Line2D([], [], color=ANKLE_AVATAR_COLOR, mec="k", marker="D", ls="none", ms=4,
                        label="avatar ankle"))
    return ax.legend(handles=h, fontsize=fontsize, loc=loc, framealpha=0.85)


def draw_frame(ax_pressure, ax_pose, take: PadTake, i: int, legend: bool = False, view="oblique",
               top: int | None = None, colorbar: bool = True) -> None:
    """One row of Fig. 3: pad frame ``i`` with its labelled feet and marks, and the pose at that moment.

    ``top``: the level drawn red (default :func:`~footsee.viz.pressure.display_range` of the frame).
    """
    from .panels import draw_pose
    from .pressure import draw_feet, draw_pressure

    spec = take.spec
    frame = take.sim.pressure.frames[i]
    share = take.sim.load_share[i]
    top = display_range(frame, spec.levels) if top is None else int(top)
    draw_pressure(ax_pressure, frame, spec=spec, top=top, colorbar=colorbar,
                  title=f"t = {i / spec.rate:.2f} s   load: left {share[0]:.0%}, right {share[1]:.0%}")
    draw_feet(ax_pressure, **frame_marks(take, i), markersize=4)
    ax_pressure.set_xlabel("user's left  <-  columns  ->  user's right", fontsize=6)
    ax_pressure.set_ylabel("front (row 0)  ->  back", fontsize=6)
    if legend:
        marks_legend(ax_pressure, loc="lower left")
    draw_pose(ax_pose, take.motion.skeleton, pose_at(take, i), spec, view, "stick", frame)
    ax_pose.set_title("pose (stick figure; left yellow, right red)", fontsize=7)


def fig3(take: PadTake, frames=None, title: str | None = None):
    """Fig. 3 for a take: one row per chosen pad frame, pressure with labelled feet beside the pose.

    ``frames``: pad frame indices (default :func:`~footsee.reporting.takes.pick_frames`:
    double support, the frame before a lift, single support). All rows share
    one colour range, :func:`~footsee.viz.pressure.display_range` of the
    shown frames. Returns the matplotlib figure.
    """
    import matplotlib.pyplot as plt

    frames = [int(i) for i in (pick_frames(take.sim) if frames is None else frames)]
    n = len(frames)
    top = display_range(take.sim.pressure.frames[frames], take.spec.levels)
    fig, axes = plt.subplots(n, 2, figsize=(7.6, 2.7 * n), dpi=100, squeeze=False,
                             gridspec_kw={"width_ratios": [1.45, 1.0]})
    for k, i in enumerate(frames):
        draw_frame(axes[k, 0], axes[k, 1], take, i, legend=(k == 0), top=top)
    fig.suptitle(title or f"pressure, labelled feet and pose: {take.name}", fontsize=10)
    fig.tight_layout()
    return fig


def _foot_crop(frame: np.ndarray, margin: int = 2) -> np.ndarray:
    nz = np.argwhere(frame > 0)
    if nz.size == 0:
        return frame
    (r0, c0), (r1, c1) = nz.min(axis=0), nz.max(axis=0)
    return frame[max(r0 - margin, 0):r1 + margin + 1, max(c0 - margin, 0):c1 + margin + 1]


def _draw_mm(ax, levels_img: np.ndarray, pitch: float, levels: int, top: int, title: str) -> None:
    from .pressure import pressure_rgba

    R, C = levels_img.shape
    mm = pitch * 1000.0
    ax.imshow(pressure_rgba(levels_img, levels, top), interpolation="nearest", origin="upper",
              extent=(0, C * mm, R * mm, 0))
    ax.set_title(title, fontsize=8)
    ax.set_xlabel("mm", fontsize=7)
    ax.set_ylabel("mm", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.set_aspect("equal")


def fscan_comparison(field: PressureField, sim_take: PadTake, sim_frame: int, foot: int, spec: PadSpec = PAPER_PAD,
                     fscan_frame: int | None = None):
    """A real F-Scan frame (native 5.08 mm, and regridded to the paper's pad) beside a simulated stance foot.

    All three in the paper's colours with the pad's calibration
    (``spec.to_levels``: ``spec.saturation_kpa`` full scale) on one colour
    range (:func:`~footsee.viz.pressure.display_range` of the three, with a
    colour bar in levels and kPa), cropped to the foot and drawn in
    millimetres on the same scale. ``foot`` (0 left, 1 right) selects the
    simulated foot by the feature labels.
    """
    import matplotlib.pyplot as plt

    from ..resample import field_to_sequence

    i = fscan_stance_frame(field) if fscan_frame is None else int(fscan_frame)
    kpa = field.loaded()[i]
    native = spec.to_levels(kpa)
    one = PressureField(field.values[i:i + 1], field.row_pitch, field.col_pitch, spec.rate, unit=field.unit)
    on_pad = field_to_sequence(one, spec).frames[0]
    sim = sim_take.sim.pressure.frames[sim_frame]
    mask = sim_take.features.labels[sim_frame] == (foot + 1)
    sim_foot = np.where(mask, sim, 0)
    top = display_range(np.concatenate([native.ravel(), on_pad.ravel(), sim_foot.ravel()]), spec.levels)
    fig, axes = plt.subplots(1, 3, figsize=(8.4, 3.8), dpi=100)
    _draw_mm(axes[0], _foot_crop(native), field.row_pitch, spec.levels, top,
             f"F-Scan, {field.row_pitch * 1000:.2f} mm\n(real, frame {i}, peak {kpa.max():.0f} kPa)")
    _draw_mm(axes[1], _foot_crop(on_pad), spec.pitch, spec.levels, top,
             f"the same on the {spec.pitch * 1000:.1f} mm pad\n(area-weighted regrid)")
    side = "left" if foot == 0 else "right"
    _draw_mm(axes[2], _foot_crop(sim_foot), spec.pitch, spec.levels, top,
             f"simulated {side} foot, {spec.pitch * 1000:.1f} mm\n(pad frame {sim_frame}, peak "
             f"{spec.to_kpa(sim_foot).max():.0f} kPa)")
    fig.suptitle(f"real in-shoe pressure beside the simulated pad (paper colours; pad full scale "
                 f"{spec.saturation_kpa:.0f} kPa)", fontsize=9)
    fig.tight_layout()
    add_pressure_colorbar(axes[-1], spec=spec, top=top, fig=fig)
    return fig
