"""Fig. 5: the two-leg split of the stepping IK (§6.1, appendix A), drawn from a real solve.

To move the leading ankle by ``c`` relative to the stance ankle, the paper
shifts the leading ankle by ``alpha c`` and the stance ankle by
``(alpha - 1) c`` relative to the pelvis, which only rises or sinks (both hips
by the same ``dy``); each leg then turns at the hip by the quaternion taking
its hip-ankle vector onto the new one (eqs. 3-5), the knee kept.
:func:`fig5` draws one solve of :func:`footsee.editing.ik.solve_two_leg`
(made on a step's touchdown pose by :func:`fig5_solve`) from the side and from
above, with the vectors named as here:

* ``a`` -- the leading leg's hip-ankle vector before, ``b`` the stance leg's;
* ``c`` -- the wanted move of the leading ankle relative to the stance ankle
  (the solve's ``applied_c``: ``c`` halved while no ``alpha`` fits);
* ``alpha c`` and ``(alpha - 1) c`` -- the two ankles' shifts relative to the pelvis;
* ``e`` -- the leading leg's new hip-ankle vector (``|e| = |a|``), ``d`` the
  stance leg's (``|d| = |b|``), both from the hips raised by ``dy``.

(The paper's appendix names the vectors a-e; which letter it gives to the
stance leg's vectors is not legible in the print, so ``b`` and ``d`` are this
module's choice; ``a`` to ``e`` for the leading leg follows eqs. 3-5.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..editing.ik import TwoLegSolution, solve_two_leg

__all__ = ["Fig5Geometry", "fig5_geometry", "fig5_solve", "fig5"]

_UP = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class Fig5Geometry:
    """The points and vectors of one two-leg solve, world metres: what :func:`fig5` draws."""

    leading: str
    hip_lead: np.ndarray
    hip_stance: np.ndarray
    ankle_lead: np.ndarray
    ankle_stance: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    alpha: float
    dy: float
    e: np.ndarray
    d: np.ndarray

    @property
    def new_ankle_lead(self) -> np.ndarray:
        return self.hip_lead + self.dy * _UP + self.e

    @property
    def new_ankle_stance(self) -> np.ndarray:
        return self.hip_stance + self.dy * _UP + self.d


def fig5_geometry(hip_l, ankle_l, hip_r, ankle_r, solution: TwoLegSolution) -> Fig5Geometry:
    """The named points and vectors of a :class:`~footsee.editing.ik.TwoLegSolution`."""
    lead = solution.leading
    hips = {"left": np.asarray(hip_l, float), "right": np.asarray(hip_r, float)}
    ankles = {"left": np.asarray(ankle_l, float), "right": np.asarray(ankle_r, float)}
    st = "right" if lead == "left" else "left"
    return Fig5Geometry(lead, hips[lead], hips[st], ankles[lead], ankles[st], ankles[lead] - hips[lead],
                        ankles[st] - hips[st], np.asarray(solution.applied_c, float), float(solution.alpha),
                        float(solution.hip_dy), np.asarray(solution.d_lead, float), np.asarray(solution.d_stance, float))


def fig5_solve(motion, frame: int, leading: str, c) -> tuple[Fig5Geometry, TwoLegSolution]:
    """The two-leg solve at ``frame`` of a motion (its hips and ankles there) for the correction ``c``."""
    sk = motion.skeleton
    pos = motion.positions()[int(frame)]
    hl, al = pos[sk.role("hip", "left")], pos[sk.role("ankle", "left")]
    hr, ar = pos[sk.role("hip", "right")], pos[sk.role("ankle", "right")]
    sol = solve_two_leg(hl, al, hr, ar, leading, c)
    return fig5_geometry(hl, al, hr, ar, sol), sol


def _arrow(ax, p, v, color, label, proj, lw=1.6, ls="-", text_offset=(4, 4)):
    p2, q2 = proj(p), proj(p + v)
    ax.annotate("", xy=q2, xytext=p2, arrowprops=dict(arrowstyle="->", color=color, lw=lw, ls=ls),
                gid=f"vector:{label}")
    mid = 0.5 * (p2 + q2)
    ax.annotate(label, mid, xytext=text_offset, textcoords="offset points", fontsize=8, color=color)


def _panel(ax, g: Fig5Geometry, proj, xlabel: str, ylabel: str, title: str) -> None:
    grey, lead_c, st_c = (0.6, 0.6, 0.6), (0.85, 0.12, 0.10), (0.95, 0.7, 0.05)
    if g.leading == "left":
        lead_c, st_c = st_c, lead_c
    pts = [g.hip_lead, g.hip_stance, g.ankle_lead, g.ankle_stance, g.new_ankle_lead, g.new_ankle_stance,
           g.hip_lead + g.dy * _UP, g.hip_stance + g.dy * _UP]
    P = np.array([proj(p) for p in pts])
    ax.plot(*P[[0, 1]].T, color=grey, lw=3, solid_capstyle="round", label="pelvis before")
    ax.plot(*P[[6, 7]].T, color="k", lw=3, solid_capstyle="round", label=f"pelvis after (dy = {1000 * g.dy:+.1f} mm)")
    _arrow(ax, g.hip_lead, g.a, grey, "a", proj, text_offset=(-12, 0))
    _arrow(ax, g.hip_stance, g.b, grey, "b", proj, text_offset=(-12, 0))
    _arrow(ax, g.ankle_lead, g.alpha * g.c, (0.1, 0.4, 0.9), r"$\alpha c$", proj, text_offset=(2, -10))
    _arrow(ax, g.ankle_stance, (g.alpha - 1.0) * g.c, (0.1, 0.6, 0.6), r"$(\alpha-1)c$", proj, text_offset=(2, -10))
    _arrow(ax, g.ankle_stance, g.c, (0.5, 0.2, 0.7), "c", proj, ls="--", text_offset=(-10, 6))
    _arrow(ax, g.hip_lead + g.dy * _UP, g.e, lead_c, "e", proj, lw=2.2, text_offset=(7, 0))
    _arrow(ax, g.hip_stance + g.dy * _UP, g.d, st_c, "d", proj, lw=2.2, text_offset=(7, 0))
    lo, hi = P.min(axis=0), P.max(axis=0)
    pad = 0.15 * max(hi - lo) + 0.02
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel(xlabel, fontsize=8)
    ax.set_ylabel(ylabel, fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_title(title, fontsize=9)


def fig5(geometry: Fig5Geometry, title: str | None = None, dpi: int = 100):
    """Fig. 5: one two-leg solve from the side (z, y) and from above (x, z); returns the figure.

    Every vector is an arrow with ``gid="vector:<name>"`` (``a``, ``b``,
    ``c``, ``$\\alpha c$``, ``$(\\alpha-1)c$``, ``e``, ``d``); a caption gives
    ``alpha``, ``|a| = |e|`` and ``|b| = |d|``.
    """
    import matplotlib.pyplot as plt

    g = geometry
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 4.6), dpi=dpi)
    _panel(axes[0], g, lambda p: np.array([p[2], p[1]]), "z, forward (m)", "y, up (m)", "from the side")
    _panel(axes[1], g, lambda p: np.array([p[0], p[2]]), "x, the avatar's left (m)", "z, forward (m)",
           "from above")
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    fig.suptitle(title or f"Fig. 5: the two-leg split, {g.leading} foot leading, "
                          f"c = ({1000 * g.c[0]:.0f}, {1000 * g.c[1]:.0f}, {1000 * g.c[2]:.0f}) mm, "
                          f"alpha = {g.alpha:.3f}", fontsize=10)
    fig.text(0.5, 0.01, f"|a| = {np.linalg.norm(g.a):.4f} m, |e| = {np.linalg.norm(g.e):.4f} m;  "
                        f"|b| = {np.linalg.norm(g.b):.4f} m, |d| = {np.linalg.norm(g.d):.4f} m  "
                        "(the hips turn, the knees keep their angle)", ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.04, 1, 0.95))
    return fig
