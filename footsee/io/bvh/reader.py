"""Reading BVH: text to :class:`~footsee.io.bvh.take.BvhTake` (metres, radians, Hz).

:func:`parse_bvh` runs the two sections' parsers (:mod:`.hierarchy`,
:mod:`.frames`), checks the values' plausible ranges (positions within
1,000 m, angles within 100,000 degrees, offsets within 10 m:
:mod:`footsee.io.limits`), turns Euler channels into rotations and folds a
translating root child into the root trajectory (see the package docstring).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import FormatError, ValidationError
from ...motion import Motion
from ...skeleton import Site, Skeleton
from .. import limits as L
from ..source import read_text
from .frames import frame_line, n_lines, parse_frames, parse_motion_header
from .hierarchy import Hierarchy, Tokens, parse_hierarchy
from .take import AXIS, DEFAULT_SCALE, BvhTake

__all__ = ["read_bvh", "read_bvh_take", "parse_bvh"]


def read_bvh(path: str | Path, *, scale: float = DEFAULT_SCALE, roles: Mapping[str, str] | None = None,
             translation_tol: float = 1e-6) -> Motion:
    """Read a BVH file as a :class:`Motion` (metres, radians, Hz).

    Parameters
    ----------
    path
        The ``.bvh`` file.
    scale
        Metres per BVH length unit (0.01 for centimetres).
    roles
        Optional role -> joint-name map for the skeleton (``{"pelvis": "Hips", ...}``).
    translation_tol
        Position channels within this many metres of the OFFSET in every frame
        count as the offset.

    Raises
    ------
    FormatError
        Malformed file, naming the file, the line and the problem.

    See Also
    --------
    read_bvh_take : the same, with the file's channels and per-frame translations.
    """
    return read_bvh_take(path, scale=scale, roles=roles, translation_tol=translation_tol).motion


def read_bvh_take(path: str | Path, *, scale: float = DEFAULT_SCALE, roles: Mapping[str, str] | None = None,
                  translation_tol: float = 1e-6) -> BvhTake:
    """Read a BVH file as a :class:`BvhTake` (Motion plus the file's channels and translations)."""
    path = Path(path)
    return parse_bvh(read_text(path), path=path, name=path.stem, scale=scale, roles=roles,
                     translation_tol=translation_tol)


def _layout(channels: list[tuple[str, ...]]):
    """Position columns ``(joint, axis, column)`` and rotation groups ``order -> (joints, columns)``."""
    pj, pa, pc = [], [], []
    groups: dict[str, tuple[list[int], list[list[int]]]] = {}
    col = 0
    for j, chs in enumerate(channels):
        rot_cols, order = [], ""
        for c in chs:
            if c.endswith("position"):
                pj.append(j)
                pa.append(AXIS[c[0]])
                pc.append(col)
            else:
                order += c[0]
                rot_cols.append(col)
            col += 1
        if order:
            g = groups.setdefault(order, ([], []))
            g[0].append(j)
            g[1].append(rot_cols)
    return (pj, pa, pc), groups


def _check_values(data: np.ndarray, h: Hierarchy, pos: tuple, scale: float, lines, first: int, path) -> None:
    """Angles within +-100,000 degrees; positions within +-1,000 m for the root (and a child it may fold),
    +-10 m for other joints (a translation relative to the parent); else the line and channel."""
    pj, _, pc = pos
    root_children = [j for j in range(1, len(h.names)) if h.parents[j] == 0]
    foldable = root_children[0] if len(root_children) == 1 and not any(j == 0 for j, _ in h.ends) else 0
    bound = np.full(data.shape[1], L.MAX_ANGLE_DEG)
    for j, c in zip(pj, pc):
        bound[c] = (L.MAX_COORDINATE if j in (0, foldable) else L.MAX_OFFSET) / scale
    bad = np.abs(data) > bound
    if bad.any():
        r, c = (int(i) for i in np.argwhere(bad)[0])
        what = f"{bound[c] * scale:g} m" if c in pc else f"{L.MAX_ANGLE_DEG:g} degrees"
        raise FormatError(path, frame_line(lines, first, r), f"value {data[r, c]:g} (channel {c + 1}) is beyond "
                                                             f"the plausible +-{what}")


def _fold(h: Hierarchy, trans: np.ndarray, offsets: np.ndarray, quats: np.ndarray, has_pos, tol: float):
    """Root trajectory, skeleton offsets, per-joint translations and the folded joint's name."""
    root = trans[:, 0].copy()
    sk_offsets = offsets.copy()
    translations: dict[str, np.ndarray] = {}
    folded = None
    root_children = [j for j in range(1, len(h.names)) if h.parents[j] == 0]
    root_has_site = any(j == 0 for j, _ in h.ends)
    for j in range(1, len(h.names)):
        if not has_pos[j]:
            continue
        tj = trans[:, j]
        if np.max(np.abs(tj - offsets[j])) <= tol:
            continue
        translations[h.names[j]] = tj.copy()
        translations[h.names[j]].setflags(write=False)
        if root_children == [j] and not root_has_site:
            # Exact for every joint below the root: joint j's world position is
            # root + R_root t_j = root' + R_root offset_j.
            root = root + Rotation.from_quat(quats[:, 0]).apply(tj - offsets[j])
            folded = h.names[j]
        else:
            sk_offsets[j] = tj.mean(axis=0)
    return root, sk_offsets, translations, folded


def _sites(h: Hierarchy, scale: float) -> tuple[Site, ...]:
    sites, count = [], {}
    for j, off in h.ends:
        count[j] = count.get(j, 0) + 1
        suffix = "_end" if count[j] == 1 else f"_end{count[j]}"
        sites.append(Site(f"{h.names[j]}{suffix}", j, tuple(float(v) * scale for v in off)))
    return tuple(sites)


def _offsets(h: Hierarchy, scale: float, path) -> np.ndarray:
    offsets = np.asarray(h.offsets, dtype=float) * scale
    L.check_finite_array(path, "OFFSET of joint", offsets[1:], L.MAX_OFFSET, "m")
    L.check_finite_array(path, "End Site OFFSET", np.asarray([o for _, o in h.ends], dtype=float).reshape(-1, 3)
                         * scale, L.MAX_OFFSET, "m")
    L.check_finite_array(path, "OFFSET of the root", offsets[:1], L.MAX_COORDINATE, "m")
    return offsets


def parse_bvh(text: str, *, path: str | Path | None = None, name: str | None = None,
              scale: float = DEFAULT_SCALE, roles: Mapping[str, str] | None = None,
              translation_tol: float = 1e-6) -> BvhTake:
    """Parse BVH text into a :class:`BvhTake` (see :func:`read_bvh` for the parameters).

    ``path`` is only used in error messages; ``name`` becomes the motion's
    name (default: the stem of ``path``, else ``""``).

    Examples
    --------
    A root turned 90 degrees about Z carries its child from +Y (10 cm) to -X:

    >>> text = '''HIERARCHY
    ... ROOT r
    ... {
    ...   OFFSET 0 0 0
    ...   CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    ...   End Site
    ...   {
    ...     OFFSET 0 10 0
    ...   }
    ... }
    ... MOTION
    ... Frames: 1
    ... Frame Time: 0.0333333
    ... 0 100 0 90 0 0
    ... '''
    >>> take = parse_bvh(text)
    >>> take.motion.rate, take.motion.skeleton.sites[0].name
    (30.0, 'r_end')
    >>> take.motion.site_positions()[0, 0].round(6) + 0.0
    array([-0.1,  1. ,  0. ])
    """
    if not (np.isfinite(scale) and scale > 0):
        raise ValidationError(f"parse_bvh: scale must be positive, got {scale!r}")
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    tk = Tokens(lines, path, n_lines(lines))
    h = parse_hierarchy(tk)
    n_frames, rate, first, frames_line = parse_motion_header(lines, tk.nums[-1], path)  # after MOTION's line
    data = parse_frames(lines, first, n_frames, sum(len(c) for c in h.channels), frames_line, path)
    (pj, pa, pc), groups = _layout(h.channels)
    _check_values(data, h, (pj, pa, pc), scale, lines, first, path)
    offsets = _offsets(h, scale, path)
    T, J = n_frames, len(h.names)
    trans = np.broadcast_to(offsets, (T, J, 3)).copy()  # the OFFSETs, position channels replacing components
    if pc:
        trans[:, pj, pa] = data[:, pc] * scale
    has_pos = np.zeros(J, dtype=bool)
    has_pos[pj] = True
    quats = np.zeros((T, J, 4))
    quats[..., 3] = 1.0
    for order, (js, cols) in groups.items():
        quats[:, js] = Rotation.from_euler(order, data[:, np.asarray(cols)], degrees=True).as_quat()
    root_file = trans[:, 0].copy()
    root, sk_offsets, translations, folded = _fold(h, trans, offsets, quats, has_pos, translation_tol)
    L.check_finite_array(path, "the root trajectory (with the folded joint)", root, L.MAX_COORDINATE, "m")
    if name is None:
        name = Path(path).stem if path is not None else ""
    try:
        sk = Skeleton(tuple(h.names), tuple(h.parents), sk_offsets, _sites(h, scale),
                      tuple((roles or {}).items()), None, h.names[0])
        motion = Motion(sk, Rotation.from_quat(quats), root, rate, name=name)
    except ValidationError as e:  # e.g. values so large that the folded root overflows
        raise FormatError(path, None, f"the file's values do not make a valid motion: {e}") from None
    root_file.setflags(write=False)
    offsets.setflags(write=False)
    return BvhTake(motion, tuple(h.channels), offsets, root_file, translations, folded,
                   None if path is None else str(path))
