"""The 3D avatar (pyvista, offscreen) at the height of a kick, the pad under it textured with the frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from footsee.reporting.takes import PadTake, pose_at, procedural_take

__all__ = ["kick_peak_frame", "avatar_png"]


def kick_peak_frame(take: PadTake, side: str = "left") -> int:
    """The pad frame where the kicking ankle is highest."""
    sk = take.motion.skeleton
    r = take.sim.frames_per_pad
    y = take.motion.positions()[:, sk.role("ankle", side), 1]
    n = len(take.sim)
    per_pad = y[: n * r].reshape(n, r).mean(axis=1)
    return int(np.argmax(per_pad))


def avatar_png(path: str | Path, label: str = "kick/left/high", seed: int = 3,
               window_size=(640, 560)) -> Path:
    """Render the avatar at the kick's peak with the pad frame on the floor; raises if VTK cannot render."""
    from footsee.viz.avatar import render_avatar

    _, take = procedural_take(label, seed)
    side = "right" if "/right/" in label else "left"
    i = kick_peak_frame(take, side)
    render_avatar(take.motion.skeleton, pose_at(take, i), take.spec, path=path, window_size=window_size,
                  pressure_frame=take.sim.pressure.frames[i], axes=True,
                  title=f"3D avatar: procedural {label} at its peak\n(pad frame {i} on the floor, paper colours)")
    return Path(path)
