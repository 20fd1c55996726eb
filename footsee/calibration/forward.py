"""The forward model S(θ): a canonical stance rolled through the pad simulator's stages."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from ..errors import ValidationError
from ..pressure import PadSpec
from ..synth.foot_model import contact_weight, foot_model, plantar_shape, sole_samples
from ..synth.pad_params import PadModelParams
from ..synth.pad_sensor import render_forces
from ..synth.plantar_load import clip_to_hull, tilt_to_cop
from ..synth.subject import subject_skeleton
from .parameters import DEFAULT_THETA, PARAMETER_NAMES, PRIOR_HIGH, PRIOR_LOW, plantar_regions_for
from .statistics import EXTRA_STAT_NAMES, STAT_NAMES, footprint_statistics, statistics_vector

__all__ = ["StanceProfile", "ForwardModel", "forward_model", "simulate_statistics", "sensitivity"]


@dataclass(frozen=True)
class StanceProfile:
    """The canonical stance of the forward model (fixed, not calibrated).

    Times are fractions of stance; curves are piecewise linear through
    ``(time, value)`` knots.

    Attributes
    ----------
    n_instants
        Snapshots per stance, at the centres of equal intervals. The fitted
        statistics change by less than 0.1 of their observation errors
        between 10 and 40 instants (the toes' peak, not fitted, by far more).
    duration
        Stance duration (s), for the sole's speeds in :func:`contact_weight`
        (F-Scan: 0.67-0.77 s).
    strike_angle_deg, foot_flat
        Heel rocker: the foot meets the floor toes-up by this angle and turns
        about the heel until flat at ``foot_flat`` (Perry & Burnfield 2010:
        foot flat at ~12 % of stance).
    heel_rise
        ``(time, angle_deg)`` knots of the hindfoot's rotation about the ball
        (the toes stay flat): heel-off at ~50-55 % of stance (terminal stance,
        Perry & Burnfield 2010).
    toe_rocker
        ``(time, angle_deg)`` knots of the toes' rotation about the toe tip
        (the ball lifts, pre-swing).
    force
        ``(time, F / F_max)`` knots of the vertical force: the median of the
        five real F-Scan stances (``FrasP01L``) at 0, 10, ..., 100 % of stance
        (``experiments/calibration_stats.py`` records it as ``stance.force``).
    cop_along
        ``(time, s)`` knots of the centre of pressure's target along the foot
        (fraction of the foot length from the heel): the median F-Scan COP
        progression at the same times (0.08 at initial contact, 0.80 at
        toe-off). It is clipped to the contacting sole's support polygon
        before the load is spread, so it is a target, not the outcome.
    """

    n_instants: int = 12
    duration: float = 0.70
    strike_angle_deg: float = 15.0
    foot_flat: float = 0.12
    heel_rise: tuple = ((0.0, 0.0), (0.55, 0.0), (0.80, 15.0), (1.0, 35.0))
    toe_rocker: tuple = ((0.0, 0.0), (0.88, 0.0), (1.0, 25.0))
    force: tuple = ((0.0, 0.13), (0.1, 0.51), (0.2, 0.83), (0.3, 0.90), (0.4, 0.81), (0.5, 0.75),
                    (0.6, 0.81), (0.7, 0.94), (0.8, 0.98), (0.9, 0.64), (1.0, 0.18))
    cop_along: tuple = ((0.0, 0.076), (0.1, 0.107), (0.2, 0.166), (0.3, 0.22), (0.4, 0.323), (0.5, 0.458),
                        (0.6, 0.576), (0.7, 0.665), (0.8, 0.725), (0.9, 0.776), (1.0, 0.803))

    def __post_init__(self) -> None:
        if int(self.n_instants) < 4:
            raise ValidationError("StanceProfile: n_instants must be >= 4")
        if not self.duration > 0:
            raise ValidationError("StanceProfile: duration must be positive")
        if not (0 < self.foot_flat < 1):
            raise ValidationError("StanceProfile: foot_flat must be in (0, 1)")
        for name in ("heel_rise", "toe_rocker", "force", "cop_along"):
            k = np.asarray(getattr(self, name), dtype=float)
            if k.ndim != 2 or k.shape[1] != 2 or k.shape[0] < 2 or np.any(np.diff(k[:, 0]) <= 0):
                raise ValidationError(f"StanceProfile: {name} must be >= 2 (time, value) knots with increasing times")

    def times(self) -> np.ndarray:
        """Instants (fractions of stance) at the centres of ``n_instants`` equal intervals."""
        n = int(self.n_instants)
        return (np.arange(n) + 0.5) / n

    def curve(self, name: str, t) -> np.ndarray:
        k = np.asarray(getattr(self, name), dtype=float)
        return np.interp(t, k[:, 0], k[:, 1])


def _stance_sites(profile: StanceProfile, length: float, s_ball: float, ankle_height: float):
    """Heel, ball, toe-tip sites ``(N, 2, 3, 3)`` and ankles ``(N, 2, 3)`` of the rolling left foot.

    The foot points along +Z with its heel site at ``z = -length / 2``, on
    ``x = 0``; the second (right) foot is parked 1 m away, off the plate.
    """
    t = profile.times()
    n = t.size
    d2r = math.pi / 180.0
    strike = np.where(t < profile.foot_flat, profile.strike_angle_deg * (1.0 - t / profile.foot_flat), 0.0) * d2r
    rise = profile.curve("heel_rise", t) * d2r
    toe = profile.curve("toe_rocker", t) * d2r
    hb, bt = s_ball * length, (1.0 - s_ball) * length
    z_heel = -0.5 * length
    yz = np.zeros((n, 3, 2))  # (instant, site, (y, z))
    pitch_up = np.zeros(n)  # hindfoot angle, toes up positive
    for i in range(n):
        if strike[i] > 0:  # heel rocker: the rigid foot turns about the heel
            e = np.array([math.sin(strike[i]), math.cos(strike[i])])
            heel = np.array([0.0, z_heel])
            yz[i] = [heel, heel + hb * e, heel + length * e]
            pitch_up[i] = strike[i]
        else:  # toe tip on the floor; toes turn about it, the hindfoot about the ball
            tip = np.array([0.0, z_heel + length])
            ball = tip + bt * np.array([math.sin(toe[i]), -math.cos(toe[i])])
            a = max(rise[i], toe[i])
            heel = ball + hb * np.array([math.sin(a), -math.cos(a)])
            yz[i] = [heel, ball, tip]
            pitch_up[i] = -a
    sites = np.zeros((n, 2, 3, 3))
    sites[..., 1] = yz[:, None, :, 0]
    sites[..., 2] = yz[:, None, :, 1]
    sites[:, 1, :, 0] = 1.0
    fwd = np.stack([np.sin(pitch_up), np.cos(pitch_up)], axis=-1)
    up = np.stack([np.cos(pitch_up), -np.sin(pitch_up)], axis=-1)
    ank_yz = yz[:, 0] + 0.25 * length * fwd + ankle_height * up  # ankle above a quarter of the foot
    ankles = np.zeros((n, 2, 3))
    ankles[..., 1] = ank_yz[:, None, 0]
    ankles[..., 2] = ank_yz[:, None, 1]
    ankles[:, 1, 0] = 1.0
    return sites, ankles


@dataclass(frozen=True, eq=False)
class ForwardModel:
    """θ -> peak-pressure image -> statistics, through the simulator's stages.

    Build it with :func:`forward_model` (cached for the defaults). Everything
    that does not depend on θ (the rolling sole's sample positions, their
    contact weights, the COP targets clipped to the support) is computed once;
    per θ only the plantar shape, the load spread (:func:`tilt_to_cop`) and
    the rendering run. Vectorised over a batch of θ.

    Attributes
    ----------
    profile, params
        The stance and the simulator parameters (contact ramps, support
        margin, bump exponent, tilt iterations; their plantar regions are the
        base shape θ modifies).
    spec
        The plate (pitch = foot length / number of sole samples along it).
    s, u
        ``(P,)`` sole samples: fraction of the foot length from the heel, and
        fraction of the width (medial positive) -- the samples of
        :func:`foot_model` for the largest shape the prior allows, so one set
        serves every θ (the others carry zero plantar pressure).
    xz, contact
        ``(N, P, 2)`` sample positions on the plate and ``(N, P)`` contact weights.
    targets, force
        ``(N, 2)`` COP targets (clipped to the default sole's shrunk support)
        and ``(N,)`` relative vertical force.
    """

    profile: StanceProfile
    params: PadModelParams
    spec: PadSpec
    s: np.ndarray
    u: np.ndarray
    xz: np.ndarray
    contact: np.ndarray
    targets: np.ndarray
    force: np.ndarray

    @property
    def pitch(self) -> float:
        return float(self.spec.pitch)

    @property
    def n_instants(self) -> int:
        return int(self.force.size)

    def plantar_base(self, thetas) -> np.ndarray:
        """``(B, P)`` plantar shape at θ on the sole samples."""
        th = np.atleast_2d(np.asarray(thetas, dtype=float))
        return np.stack([plantar_shape(self.s, self.u, plantar_regions_for(t, self.params.plantar_regions),
                                       self.params.bump_exponent)[0] for t in th])

    def frames(self, thetas) -> np.ndarray:
        """``(B, N, rows, cols)`` relative pressure (force / sensel area, force in units of F_max)."""
        th = np.atleast_2d(np.asarray(thetas, dtype=float))
        B, N = th.shape[0], self.n_instants
        base = self.plantar_base(th)
        # samples no θ of the batch loads carry nothing: leave them out (speed only)
        keep = np.flatnonzero(base.any(axis=0))
        w = (base[:, None, keep] * self.contact[None][:, :, keep]).reshape(B * N, -1)
        P = keep.size
        xz = np.broadcast_to(self.xz[None][:, :, keep], (B, N, P, 2)).reshape(B * N, P, 2)
        tg = np.broadcast_to(self.targets[None], (B, N, 2)).reshape(B * N, 2)
        frac, _ = tilt_to_cop(w, xz, tg, iterations=self.params.tilt_iterations)
        forces = frac * np.tile(self.force, B)[:, None]
        fidx = np.broadcast_to(np.arange(B * N)[:, None], forces.shape).ravel()
        grid = render_forces(xz.reshape(-1, 2), forces.ravel(), fidx, B * N, self.spec)[:, 0]
        return grid.reshape(B, N, *self.spec.shape) / self.spec.sensel_area

    def peak_images(self, thetas) -> np.ndarray:
        """``(B, rows, cols)`` peak pressure over the stance."""
        return self.frames(thetas).max(axis=1)

    def statistics(self, thetas) -> np.ndarray:
        """``(B, K)`` statistics (:data:`STAT_NAMES`) of the peak images; NaN where undefined."""
        out = []
        for img in self.peak_images(thetas):
            try:
                out.append(statistics_vector(img, self.pitch))
            except ValidationError:
                out.append(np.full(len(STAT_NAMES), np.nan))
        return np.array(out)


def _build_forward_model(profile: StanceProfile, params: PadModelParams, body_height: float,
                         target_pitch: float) -> ForwardModel:
    sk = subject_skeleton(float(body_height))
    L = float(sk.foot.length)
    ns = max(8, int(round(L / target_pitch)))
    pitch = L / ns
    spacing = pitch * (1.0 + 1e-9)  # foot_model takes ceil(L / spacing): exactly ns samples along
    # the largest sole any θ of the prior box can load: every size parameter at its upper bound
    widest = replace(params, plantar_regions=plantar_regions_for(PRIOR_HIGH, params.plantar_regions))
    foot = foot_model(sk, spacing, widest)
    foot0 = foot_model(sk, spacing, params)
    sites, ankles = _stance_sites(profile, foot.length, foot.s_ball, float(sk.foot.ankle_height))
    dt = profile.duration / profile.n_instants

    def rolled(f):
        X = sole_samples(f, sites, ankles)[:, 0]  # (N, P, 3), left foot
        speed = np.linalg.norm(np.gradient(X, dt, axis=0), axis=-1)
        return X[..., [0, 2]], contact_weight(X[..., 1], speed, params)

    xz, c = rolled(foot)
    # COP targets: along the foot's axis (heel -> ball -> toe tip sites) at cop_along, clipped to the
    # default sole's support polygon as simulate_pad clips the COP: hull shrunk by support_margin towards
    # the contact-weighted centre, vertices in contact >= support_contact, toes only when nothing else is down.
    xz0, c0 = rolled(foot0)
    t = profile.times()
    s_cop = profile.curve("cop_along", t)
    sb = foot.s_ball
    H, Bl, T = (sites[:, 0, k][:, [0, 2]] for k in range(3))
    rear = s_cop <= sb
    f_rear = np.where(rear, s_cop / sb, 0.0)[:, None]
    f_front = np.where(rear, 0.0, (s_cop - sb) / (1.0 - sb))[:, None]
    target = np.where(rear[:, None], H + f_rear * (Bl - H), Bl + f_front * (T - Bl))
    w0 = foot0.base[None] * c0
    W0 = w0.sum(axis=1)
    centre = np.einsum("np,npi->ni", w0, xz0) / np.where(W0 > 0, W0, 1.0)[:, None]
    hv = foot0.hull
    hverts = xz0[:, hv]
    dv = hverts - centre[:, None]
    dn = np.linalg.norm(dv, axis=-1, keepdims=True)
    hverts = centre[:, None] + dv * np.clip(1.0 - params.support_margin / np.where(dn > 0, dn, 1.0), 0.0, None)
    act = c0[:, hv] >= params.support_contact
    toe_v = foot0.part[hv] == 3
    act = act & ~(toe_v & (act & ~toe_v).any(axis=-1, keepdims=True))
    target = clip_to_hull(target, hverts, act)

    # the plate: pitch L / ns, rows - ns and cols - nu even, so a flat foot's samples sit on sensel centres
    nu = max(4, int(math.ceil(foot.width / spacing)))  # foot_model's samples across
    rows, cols = ns + 8, nu + 8
    spec = PadSpec(rows=rows, cols=cols, pitch=pitch, rate=profile.n_instants / profile.duration,
                   saturation_kpa=1e9, threshold_kpa=0.0, x0=0.0, z0=0.0, name="calibration plate")
    force = profile.curve("force", t)
    arrays = [foot.s.copy(), foot.u / foot.width, xz, c, target, force]
    for a in arrays:
        a.setflags(write=False)  # the model is cached and shared
    s_, u_, xz, c, target, force = arrays
    return ForwardModel(profile=profile, params=params, spec=spec, s=s_, u=u_, xz=xz, contact=c, targets=target,
                        force=force)


@lru_cache(maxsize=8)
def _cached_model(profile: StanceProfile, params: PadModelParams, body_height: float, target_pitch: float):
    return _build_forward_model(profile, params, body_height, target_pitch)


def forward_model(profile: StanceProfile | None = None, params: PadModelParams | None = None,
                  body_height: float = 1.75, target_pitch: float = 0.00508) -> ForwardModel:
    """The forward model for a stance, simulator parameters and foot (cached).

    ``body_height`` picks the common skeleton's foot (1.75 m: 0.266 m x
    0.096 m); ``target_pitch`` the plate's approximate pitch (F-Scan's
    5.08 mm; the actual pitch is the foot length over a whole number of
    samples).
    """
    return _cached_model(profile or StanceProfile(), params or PadModelParams(), float(body_height),
                         float(target_pitch))


def simulate_statistics(theta, model: ForwardModel | None = None) -> np.ndarray:
    """S(θ): the ``(K,)`` statistics of the simulated peak-pressure footprint.

    >>> s = simulate_statistics(DEFAULT_THETA)
    >>> s.shape == (len(STAT_NAMES),)
    True
    """
    model = model or forward_model()
    return model.statistics(np.asarray(theta, dtype=float)[None])[0]


def sensitivity(theta=None, model: ForwardModel | None = None, rel_step: float = 0.1):
    """How much each statistic moves per quarter of each parameter's prior box.

    Central differences ``dS/dθ_j x (high_j - low_j) / 4`` at θ (default the
    simulator's defaults), step ``rel_step`` of the box width. Two extra rows
    vary region *amplitudes* that θ leaves out -- the heel's and the toes'
    (by 0.25 around the default, relative) -- to show that they hardly move
    any statistic: a region that carries the load alone (the heel at loading
    response, the toes at toe-off) has the same peak whatever its amplitude
    relative to the others.

    Returns
    -------
    rows : list of str
        Parameter names, then ``"heel amplitude (fixed)"``, ``"toe amplitudes (fixed)"``.
    table : (n_params + 2, K + 1) ndarray
        Columns :data:`STAT_NAMES` then :data:`EXTRA_STAT_NAMES`.
    """
    model = model or forward_model()
    theta = DEFAULT_THETA if theta is None else np.asarray(theta, dtype=float)
    width = PRIOR_HIGH - PRIOR_LOW
    names = STAT_NAMES + EXTRA_STAT_NAMES

    def all_stats(m, thetas):
        out = []
        for img in m.peak_images(thetas):
            d = footprint_statistics(img, m.pitch)
            out.append([d[k] for k in names])
        return np.array(out)

    table = []
    for j in range(theta.size):
        h = rel_step * width[j]
        tp, tm = theta.copy(), theta.copy()
        tp[j] += h
        tm[j] -= h
        sp, sm = all_stats(model, np.stack([tp, tm]))
        table.append((sp - sm) / (2 * h) * width[j] / 4)
    base = model.params.plantar_regions
    for which in (lambda r: r.name == "heel", lambda r: r.part == "toes"):
        st = []
        for a in (1.1, 0.9):
            regs = tuple(replace(r, amplitude=r.amplitude * a) if which(r) else r for r in base)
            st.append(all_stats(forward_model(model.profile, replace(model.params, plantar_regions=regs)),
                                theta[None])[0])
        table.append((st[0] - st[1]) / 0.2 * 0.25)
    return list(PARAMETER_NAMES) + ["heel amplitude (fixed)", "toe amplitudes (fixed)"], np.array(table)
