"""The real step of the stepping IK (§6.1): a whole swing corrected so the leading foot lands where the user's did.

:func:`correct_step` keeps the stance ankle fixed, blends the two-leg solve's
hip rotations in over the swing, re-roots at the stance ankle, counter-rotates
the ankles, flexes the swing knee where the sole would go through the floor and
checks the centre of mass against the support polygon; :func:`correct_steps`
carries what a step could not absorb into the next.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from ...errors import ValidationError
from ...motion import Motion
from ...skeleton import Skeleton, site_positions
from ..blend import ease_function

from .two_leg import _OTHER, TwoLegSolution, _side, _vec3, solve_two_leg

__all__ = [
    "StepCorrection",
    "correct_step",
    "apply_step_correction",
    "Step",
    "correct_steps",
    "center_of_mass",
    "support_margin",
    "knee_angles",
]

# --------------------------------------------------------------------------- body checks
# Winter (2009) Table 4.1 segment mass fractions and COM positions along the
# segment (from the proximal end). Trunk and head lumped on the midline.
_SEGMENTS = (
    # (proximal role, distal role, sided, mass fraction, com fraction)
    ("pelvis", "neck", False, 0.497, 0.5),
    ("head", None, False, 0.081, 0.0),
    ("hip", "knee", True, 0.100, 0.433),
    ("knee", "ankle", True, 0.0465, 0.433),
    ("ankle", "toe", True, 0.0145, 0.5),
    ("shoulder", "elbow", True, 0.028, 0.436),
    ("elbow", "wrist", True, 0.016, 0.430),
    ("wrist", None, True, 0.006, 0.0),
)


def center_of_mass(motion: Motion, positions: np.ndarray | None = None) -> np.ndarray:
    """Whole-body centre of mass ``(T, 3)`` from Winter's segment table.

    Uses the skeleton roles (pelvis, neck, head, hip, knee, ankle, toe,
    shoulder, elbow, wrist); a skeleton lacking one of them gets the plain
    mean of its joint positions.
    """
    pos = motion.positions() if positions is None else positions
    sk = motion.skeleton
    try:
        total = np.zeros(pos.shape[:-2] + (3,))
        mass = 0.0
        for prox, dist, sided, m, f in _SEGMENTS:
            for side in (("left", "right") if sided else (None,)):
                p = pos[..., sk.role(prox, side), :]
                if dist is not None:
                    p = p + f * (pos[..., sk.role(dist, side), :] - p)
                total += m * p
                mass += m
        return total / mass
    except KeyError:
        return pos.mean(axis=-2)


def _foot_outline(motion: Motion, positions, world_rot_q, side: str) -> np.ndarray:
    """Sole outline points ``(T, P, 3)``: heel, ball, toe tip, each widened by ± half the foot width."""
    sk = motion.skeleton
    sfx = "_l" if side == "left" else "_r"
    names = [n + sfx for n in ("heel", "ball", "toetip")]
    idx = []
    for n in names:
        try:
            idx.append(sk.site_index(n))
        except KeyError:
            pass
    sites = site_positions(sk, positions, Rotation.from_quat(world_rot_q))
    ank = sk.role("ankle", side)
    if not idx:
        pts = positions[:, ank:ank + 1]
    else:
        pts = sites[:, idx]
    width = sk.foot.width if sk.foot is not None else 0.09
    lat = Rotation.from_quat(world_rot_q[:, ank]).apply(np.array([1.0, 0.0, 0.0]))
    return np.concatenate([pts + 0.5 * width * lat[:, None], pts - 0.5 * width * lat[:, None]], axis=1)


def support_margin(motion: Motion, support: np.ndarray) -> np.ndarray:
    """Signed planar distance ``(T,)`` from the COM to the edge of the support polygon.

    ``support`` is ``(T, 2)`` bool: which feet (left, right) carry weight.
    The polygon is the convex hull (x, z) of the supporting soles' outlines
    (heel, ball and toe tip sites widened by the foot width). Positive inside
    (exact distance to the nearest edge), negative outside (minus the largest
    distance beyond an edge line); ``nan`` where no foot supports.
    """
    pos, rw = motion.fk()
    q = rw.as_quat()
    com = center_of_mass(motion, pos)
    sup = np.asarray(support, dtype=bool)
    if sup.shape != (motion.n_frames, 2):
        raise ValidationError(f"support_margin: support must be ({motion.n_frames}, 2), got {sup.shape}")
    outl = {s: _foot_outline(motion, pos, q, s) for s in ("left", "right")}
    out = np.full(motion.n_frames, np.nan)
    for t in range(motion.n_frames):
        pts = [outl[s][t] for k, s in enumerate(("left", "right")) if sup[t, k]]
        if not pts:
            continue
        p2 = np.concatenate(pts)[:, [0, 2]]
        try:
            hull = ConvexHull(p2)
        except Exception:  # degenerate (collinear) outline
            continue
        x = com[t, [0, 2]]
        dist = hull.equations[:, :2] @ x + hull.equations[:, 2]
        out[t] = -float(np.max(dist))
    return out


def knee_angles(motion: Motion, side: str) -> np.ndarray:
    """Knee flexion ``(T,)``: the angle between the thigh and shank (radians, 0 straight)."""
    pos = motion.positions()
    sk = motion.skeleton
    h = pos[:, sk.role("hip", side)]
    k = pos[:, sk.role("knee", side)]
    a = pos[:, sk.role("ankle", side)]
    u = k - h
    v = a - k
    cr = np.linalg.norm(np.cross(u, v), axis=-1)
    return np.arctan2(cr, np.sum(u * v, axis=-1))


# --------------------------------------------------------------------------- the real step
@dataclass(frozen=True, eq=False)
class StepCorrection:
    """Result of :func:`correct_step`.

    Attributes
    ----------
    motion
        The corrected motion.
    solution
        The two-leg solve at touchdown.
    weights
        ``(T,)`` blend weight of the leading hip rotation (0 before take-off, 1 from touchdown).
    stance_weights
        ``(T,)`` blend weight of the stance hip rotation (as ``weights``, then
        blended out over ``release`` if given).
    root_offset
        ``(T, 3)`` displacement added to the root (the stance-ankle re-rooting).
    knee_flexion
        ``(T,)`` knee flexion added to the leading leg for floor clearance (radians).
    clearance_unmet
        Frames where even the largest allowed flexion could not clear the floor.
    com_margin, com_margin_original
        Support-polygon margin of the COM (:func:`support_margin`) in the
        corrected and the original motion (metres, positive inside); None
        when :func:`correct_step` was asked not to check them.
    """

    motion: Motion
    solution: TwoLegSolution
    weights: np.ndarray
    stance_weights: np.ndarray
    root_offset: np.ndarray
    knee_flexion: np.ndarray
    clearance_unmet: np.ndarray
    com_margin: np.ndarray | None
    com_margin_original: np.ndarray | None

    @property
    def com_inside(self) -> np.ndarray:
        """Frames whose COM projects inside the support polygon (``nan`` margins count as outside)."""
        if self.com_margin is None:
            raise ValidationError("StepCorrection.com_inside: the correction was made with com_check=False")
        return np.nan_to_num(self.com_margin, nan=-1.0) >= 0


def _sole_heights(sk: Skeleton, pos: np.ndarray, rwq: np.ndarray, side: str) -> np.ndarray:
    """Lowest sole-site height ``(T,)`` of a foot (its ankle height minus the foot's ankle height if no sites)."""
    sfx = "_l" if side == "left" else "_r"
    idx = [i for i, s in enumerate(sk.sites) if s.name in (f"heel{sfx}", f"ball{sfx}", f"toetip{sfx}")]
    if not idx:
        ah = sk.foot.ankle_height if sk.foot is not None else 0.0
        return pos[:, sk.role("ankle", side), 1] - ah
    sp = site_positions(sk, pos, Rotation.from_quat(rwq))
    return sp[:, idx, 1].min(axis=1)


def correct_step(motion: Motion, c, leading: str, takeoff: int, touchdown: int, *,
                 floor: float = 0.0, clearance_tol: float = 1e-4, max_knee_flexion: float = 1.5,
                 knee_axis=(1.0, 0.0, 0.0), counter_rotate_lead: bool = True,
                 ease: str = "smoothstep", max_halvings: int = 12,
                 release: tuple[int, int] | None = None, com_check: bool = True) -> StepCorrection:
    """Move the leading foot's landing by ``c`` relative to the stance foot (§6.1).

    Parameters
    ----------
    motion
        The step. The ``leading`` foot lifts at frame ``takeoff`` and lands at
        frame ``touchdown``; the other foot supports in between.
    c
        Desired displacement of the leading ankle at touchdown relative to the
        stance ankle (3-vector or planar ``(x, z)``, metres). It may be reduced
        (see :func:`solve_two_leg`); the result's ``solution.remainder_c`` is
        what is left for the next step.
    leading
        ``"left"`` or ``"right"``.
    takeoff, touchdown
        Frames, ``0 <= takeoff < touchdown < T``.
    floor
        Floor height for the clearance check.
    clearance_tol
        Penetration (metres) tolerated before flexing the knee.
    max_knee_flexion
        Largest added knee flexion (radians).
    knee_axis
        Knee flexion axis in the knee's local frame (+X on the common skeleton,
        positive angle = flexion).
    counter_rotate_lead
        Also keep the leading foot's world orientation (as the stance foot's),
        so it lands with the source motion's foot attitude.
    ease
        Blend profile of the hip rotations over the swing.
    release
        ``(start, stop)`` frames after touchdown (normally the stance foot's
        next swing) over which the stance leg's hip rotation is blended out
        again, so that its next landing is the source motion's (relative to
        the then stance foot) plus whatever the next step's correction adds.
        ``None`` holds it to the end.
    com_check
        Compute the support-polygon margins of the COM (``com_margin``,
        ``com_margin_original``; a convex hull per frame, most of this
        function's cost). Off, both are None (the online controller does not
        use them).

    Notes
    -----
    * The two-leg problem is solved on the touchdown pose, giving world-frame
      hip rotations ``q``; each is turned into the pelvis frame at touchdown
      and applied with weight ``w(t)`` (0 up to take-off, eased to 1 at
      touchdown, 1 afterwards): local hip ``<- (P^-1 q P)^w * hip``.
    * The root is re-expressed at the stance ankle: after take-off the root is
      translated so that the stance ankle stays where the source motion has
      it. After touchdown it is re-expressed at the leading ankle (the next
      stance foot), kept at its source position plus ``applied_c``; both
      anchors agree at touchdown, so the root path is continuous, and a
      following step, corrected in turn (:func:`correct_steps`), composes on
      this one. The hip rotations are held after touchdown (the leading one
      for good, the stance one until ``release``).
    * Ankles are counter-rotated (opposite of the hip rotation) so the feet
      keep their world orientation; the stance foot stays flat.
    * Knee flexion is added to the leading leg only at swing frames where its
      sole would go below ``floor``; the ankle is counter-rotated by the same
      amount so the foot translates rigidly, and the smallest angle that
      lifts the sole back to the floor is taken. Knee angles are never
      changed at stance or at touchdown.
    * The COM is checked against the support polygon (the stance foot during
      the swing, both feet otherwise) and reported, not enforced.
    """
    leading = _side(leading)
    stance = _OTHER[leading]
    T = motion.n_frames
    takeoff, touchdown = int(takeoff), int(touchdown)
    if not (0 <= takeoff < touchdown < T):
        raise ValidationError(f"correct_step: need 0 <= takeoff < touchdown < {T}, got {takeoff}, {touchdown}")
    sk = motion.skeleton
    pos, rw = motion.fk()
    rwq = rw.as_quat()
    legs = _LegJoints(sk)
    td = touchdown
    sol = solve_two_leg(pos[td, legs.hip["left"]], pos[td, legs.ankle["left"]], pos[td, legs.hip["right"]],
                        pos[td, legs.ankle["right"]], leading, c, max_halvings=max_halvings)
    w, ws = _swing_weights(T, takeoff, td, ease, release)
    swing = (np.arange(T) > takeoff) & (np.arange(T) < td)
    q_loc = _rotate_hips(sk, motion.quats().copy(), rwq[td], legs, {leading: sol.q_lead, stance: sol.q_stance},
                         {leading: w, stance: ws})
    feet = [stance] + ([leading] if counter_rotate_lead else [])
    q_loc = _counter_rotate_ankles(motion, q_loc, rwq, legs, feet)
    off, root = _reroot(motion, q_loc, pos, legs, leading, sol.applied_c, takeoff, td)
    pos_new, rw_new = motion.with_(rotations=Rotation.from_quat(q_loc), root_positions=root).fk()
    flex, unmet, q_loc = _clearance_flexion(sk, q_loc, pos_new, rw_new.as_quat(), legs, leading, swing, floor,
                                            clearance_tol, max_knee_flexion, knee_axis)
    out = motion.with_(rotations=Rotation.from_quat(q_loc), root_positions=root)
    margins = (None, None)
    if com_check:
        support = np.ones((T, 2), dtype=bool)
        support[swing, 0 if leading == "left" else 1] = False
        margins = (support_margin(out, support), support_margin(motion, support))
    return StepCorrection(
        motion=out, solution=sol, weights=w, stance_weights=ws, root_offset=off, knee_flexion=flex,
        clearance_unmet=np.flatnonzero(unmet), com_margin=margins[0], com_margin_original=margins[1],
    )


class _LegJoints:
    """Hip, knee and ankle joint indices of both legs of a skeleton, by side."""

    def __init__(self, sk: Skeleton) -> None:
        self.hip = {s: sk.role("hip", s) for s in ("left", "right")}
        self.knee = {s: sk.role("knee", s) for s in ("left", "right")}
        self.ankle = {s: sk.role("ankle", s) for s in ("left", "right")}


def _swing_weights(T: int, takeoff: int, td: int, ease: str, release) -> tuple[np.ndarray, np.ndarray]:
    """Blend weights of the leading and the stance hip rotations: 0 to take-off, eased to 1 at touchdown.

    The stance weight is blended out again over ``release`` (see :func:`correct_step`).
    """
    t = np.arange(T)
    w = np.zeros(T)
    swing = (t > takeoff) & (t < td)
    w[swing] = ease_function(ease)((t[swing] - takeoff) / (td - takeoff))
    w[t >= td] = 1.0
    ws = w.copy()
    if release is not None:
        r0, r1 = int(release[0]), int(release[1])
        if not (td <= r0 < r1):
            raise ValidationError(f"correct_step: release ({r0}, {r1}) must start at or after touchdown {td}")
        ws[t >= r0] = 1.0 - ease_function(ease)((t[t >= r0] - r0) / (r1 - r0))
    return w, ws


def _rotate_hips(sk: Skeleton, q_loc: np.ndarray, rwq_td: np.ndarray, legs: _LegJoints, q_world: dict,
                 weights: dict) -> np.ndarray:
    """Each hip's world rotation at touchdown, turned into the pelvis frame, applied with its weight per frame.

    Local hip ``<- (P^-1 q P)^w * hip`` with ``P`` the parent's world rotation
    at touchdown (``rwq_td``: world quaternions of that frame).
    """
    for s in ("left", "right"):
        j = legs.hip[s]
        P_td = Rotation.from_quat(rwq_td[sk.parents[j]])
        D = (P_td.inv() * q_world[s] * P_td).as_rotvec()  # pelvis-frame delta at touchdown
        Dw = Rotation.from_rotvec(weights[s][:, None] * D[None, :])
        q_loc[:, j] = (Dw * Rotation.from_quat(q_loc[:, j])).as_quat()
    return q_loc


def _counter_rotate_ankles(motion: Motion, q_loc: np.ndarray, rwq: np.ndarray, legs: _LegJoints, feet) -> np.ndarray:
    """Keep the feet's world orientation: new local ankle = (new world knee)^-1 * old world ankle."""
    _, rw_new = motion.with_(rotations=Rotation.from_quat(q_loc)).fk()
    rwq_new = rw_new.as_quat()
    for s in feet:
        q_loc[:, legs.ankle[s]] = (Rotation.from_quat(rwq_new[:, legs.knee[s]]).inv()
                                   * Rotation.from_quat(rwq[:, legs.ankle[s]])).as_quat()
    return q_loc


def _reroot(motion: Motion, q_loc: np.ndarray, pos: np.ndarray, legs: _LegJoints, leading: str, applied_c,
            takeoff: int, td: int) -> tuple[np.ndarray, np.ndarray]:
    """Root offset and root: at the stance ankle during the swing, at the moved leading ankle after touchdown."""
    stance = _OTHER[leading]
    t = np.arange(motion.n_frames)
    pos_new, _ = motion.with_(rotations=Rotation.from_quat(q_loc)).fk()
    off = pos[:, legs.ankle[stance]] - pos_new[:, legs.ankle[stance]]
    after = t > td
    off[after] = pos[after, legs.ankle[leading]] + applied_c - pos_new[after, legs.ankle[leading]]
    off[t <= takeoff] = 0.0
    return off, motion.root_positions + off


def _clearance_flexion(sk: Skeleton, q_loc: np.ndarray, pos: np.ndarray, rwq: np.ndarray, legs: _LegJoints,
                       leading: str, swing: np.ndarray, floor: float, clearance_tol: float,
                       max_knee_flexion: float, knee_axis) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Knee flexion of the leading leg where its sole would go through the floor during the swing.

    Returns ``(flexion (T,), unmet (T,) bool, q_loc)``; the knee is flexed
    and the ankle counter-rotated by the same angle (the foot translates
    rigidly). The smallest angle lifting the sole back to the floor is found
    on a grid, then refined by bisection (:func:`_smallest_flexion`).
    """
    T = q_loc.shape[0]
    flex = np.zeros(T)
    unmet = np.zeros(T, dtype=bool)
    h = _sole_heights(sk, pos, rwq, leading)
    need = swing & (h < floor - clearance_tol)
    if not np.any(need):
        return flex, unmet, q_loc
    ax = np.asarray(knee_axis, dtype=float)
    ax = ax / np.linalg.norm(ax)
    s_off = np.array(sk.offsets[legs.ankle[leading]], dtype=float)
    frames = np.flatnonzero(need)
    Rk = Rotation.from_quat(rwq[frames, legs.knee[leading]]).as_matrix()  # (F, 3, 3)
    grid = np.linspace(0.0, max_knee_flexion, _FLEX_GRID)
    ds = Rotation.from_rotvec(grid[:, None] * ax[None, :]).apply(s_off) - s_off  # (G, 3)
    lift = Rk[:, 1, :] @ ds.T  # (F, G) ankle lift of each flexion on the grid
    for n, f in enumerate(frames):
        flex[f], unmet[f] = _smallest_flexion(Rk[n, 1, :], floor - h[f], lift[n], grid, ax, s_off)
    Rf = Rotation.from_rotvec(flex[:, None] * ax[None, :])
    kn, an = legs.knee[leading], legs.ankle[leading]
    kq = Rotation.from_quat(q_loc[:, kn])
    q_loc[:, kn] = np.where(flex[:, None] > 0, (kq * Rf).as_quat(), q_loc[:, kn])
    aq = Rotation.from_quat(q_loc[:, an])
    q_loc[:, an] = np.where(flex[:, None] > 0, (Rf.inv() * aq).as_quat(), q_loc[:, an])
    return flex, unmet, q_loc


_FLEX_GRID = 301
_FLEX_BISECTIONS = 40


def _smallest_flexion(knee_row_y: np.ndarray, depth: float, lift: np.ndarray, grid: np.ndarray, ax: np.ndarray,
                      s_off: np.ndarray) -> tuple[float, bool]:
    """Smallest knee flexion lifting the ankle by ``depth``: ``(angle, unmet)``.

    The ankle's vertical displacement for a flexion ``theta`` is the knee's
    world rotation (its Y row, ``knee_row_y``) times ``(R(theta) - I)``
    applied to the ankle offset ``s_off``; ``lift`` holds it on the ``grid``
    of angles. The grid brackets the first sufficient angle and 40 bisections
    refine it; ``unmet`` when even the grid's largest angle is not enough.
    """
    hit = np.flatnonzero(lift >= depth)
    if hit.size == 0:
        return float(grid[-1]), True
    g = hit[0]
    if g == 0:
        return 0.0, False
    lo, hi = grid[g - 1], grid[g]
    for _ in range(_FLEX_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if knee_row_y @ (Rotation.from_rotvec(mid * ax).apply(s_off) - s_off) >= depth:
            hi = mid
        else:
            lo = mid
    return hi, False


def apply_step_correction(motion: Motion, c, leading: str, takeoff: int, touchdown: int, **kw) -> Motion:
    """:func:`correct_step` returning only the corrected motion."""
    return correct_step(motion, c, leading, takeoff, touchdown, **kw).motion


@dataclass(frozen=True)
class Step:
    """One step of a motion: the ``leading`` foot lifts at ``takeoff`` and lands at ``touchdown``."""

    leading: str
    takeoff: int
    touchdown: int


def correct_steps(motion: Motion, steps: Sequence[Step], corrections: Sequence, **kw) -> tuple[Motion, list[StepCorrection]]:
    """Correct successive steps, carrying each step's unapplied remainder into the next.

    Step ``k`` is asked for ``corrections[k] + remainder_{k-1}``; steps are
    applied in order to the motion corrected so far. Each step's displacement
    holds after its touchdown (the root is anchored at the foot that landed),
    and when the next step is led by this step's stance foot, the stance hip
    rotation is released over that next swing (see :func:`correct_step`).
    """
    if len(steps) != len(corrections):
        raise ValidationError(f"correct_steps: {len(steps)} steps but {len(corrections)} corrections")
    carry = np.zeros(3)
    results = []
    m = motion
    for k, (st, c) in enumerate(zip(steps, corrections)):
        release = None
        if k + 1 < len(steps) and _side(steps[k + 1].leading) == _OTHER[_side(st.leading)]:
            release = (steps[k + 1].takeoff, steps[k + 1].touchdown)
        res = correct_step(m, _vec3(c) + carry, st.leading, st.takeoff, st.touchdown, release=release, **kw)
        carry = res.solution.remainder_c
        results.append(res)
        m = res.motion
    return m, results
