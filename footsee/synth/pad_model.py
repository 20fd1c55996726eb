"""Pressure-pad simulator: a motion in, the pad's ``uint8`` frames out, in sync.

No public recording pairs a pressure pad with full-body mocap, so FootSee's
database (Yin & Pai 2003, §4.1: motion at 60 Hz recorded in sync with an
XSensor pad at 12 Hz) is simulated from motion. :func:`simulate_pad` chains
small pure stages, each testable on its own:

1. **Placement** (:func:`estimate_placement`) -- the take is put on the pad as
   a performer stands on it: the floor height is estimated robustly
   (:func:`estimate_floor`), the initial facing (hips' left-right axis) is
   turned to the pad's forward axis +Z (row 0), and the feet's centre is put
   on the pad's centre. What travels off the pad is lost, as on a real pad.
2. **Forces** (:func:`com_dynamics`) -- the whole-body COM from Winter's
   segment table (:mod:`footsee.synth.anthropometry`), low-passed (zero-phase
   Butterworth) before differentiating; vertical force ``F = m (g + ÿ_c)``
   floored at 0 (and 0 without contact), centre of pressure from the
   inverted pendulum ``p = x_c - h ẍ_c / (g + ÿ_c)`` whose dynamic term is
   bounded by a physiological COM-COP inclination (mocap accelerations
   overshoot it; see ``cop_inclination_limit_deg``).
3. **Contact** (:func:`contact_weight`, :func:`sole_samples`) -- every point
   of the sole (heel, ball and toe-tip sites with the foot's width) gets a
   soft contact weight from its height and speed, so heel strike, flat foot,
   heel-off and toe-off follow from the geometry.
4. **Load** -- the COP is clipped to the support polygon
   (:func:`clip_to_hull`: convex hull of the contacting sole, shrunk by
   ``support_margin``; the toes count only once the metatarsal heads are
   up), split between the feet by its position between the feet's supports
   (:func:`load_split`; one foot in contact carries everything). Each foot's
   share of the COP keeps the quasi-static part (COM over the foot) and the
   part of the dynamic term its support can explain (``cop_error_*``), and
   is spread over a plantar shape
   (heel, lateral midfoot, metatarsal heads, toes: :func:`plantar_shape`)
   pressed into that elastic bed by two rigid plates, rearfoot and forefoot
   (hinged at the midtarsal joints, sharing the load by the lever rule), so
   that the centroid is that foot's share of the COP (:func:`tilt_to_cop`:
   Winkler foundation, linear pressure with lift-off).
5. **Sensor** (:func:`render_forces`, :func:`sensor_readout`) -- the sole,
   sampled at a third of the pitch, is area-integrated onto the sensels (the
   forces of the samples inside a sensel add up, i.e. 3 x 3 supersampling),
   divided by the sensel area, calibrated with ``spec.to_levels`` (0 below
   the threshold, saturating at the top level) after fixed-pattern gain,
   multiplicative and additive noise and optional dead sensels.

Timing (shared clock): pad frame ``i`` covers motion frames
``[i r, (i + 1) r)`` with ``r = motion.rate / spec.rate`` (5 at 60 / 12 Hz);
its timestamp is ``i / spec.rate``. The pad frame is a snapshot at the
interval's centre (motion frame ``i r + (r - 1) / 2``; a real pad samples
each sensel once per scan) unless ``params.subframes > 1``, which averages
that many evenly spaced instants of the interval. The frame count is
``floor(T / r)``: a trailing partial group of motion frames makes no frame
(a pad frame exists only once its interval has ended). A non-integer ``r``
resamples the motion first to ``ceil(rate / pad_rate) * pad_rate`` Hz (with a
:class:`UserWarning`); :attr:`PadSimulation.motion_rate` and
``frames_per_pad`` say which clock the ground truth refers to.

All parameters live in :class:`PadModelParams`, each with its source
(:func:`parameter_table` lists them).

Stages 3-5 run per instant in compiled loops (:mod:`~footsee.synth.pad_kernel`,
``engine="compiled"``, the default) or as the numpy stages of the modules
below over whole chunks of instants (``engine="reference"``), which the
compiled path is tested against: the same frames on the default data.

One module per concept; this one chains them and re-exports their public
names: :mod:`~footsee.synth.pad_params` (the parameter table),
:mod:`~footsee.synth.pad_placement` (stage 1),
:mod:`~footsee.synth.foot_model` (foot geometry, sole samples, contact:
stage 3), :mod:`~footsee.synth.plantar_load` (forces and the plantar
pressure model: stages 2 and 4), :mod:`~footsee.synth.pad_sensor` (stage 5).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import ValidationError
from ..motion import Motion
from ..pressure import PAPER_PAD, PadSpec, PressureSequence
from ..sole import SOLE_SITES
from .anthropometry import body_height, body_mass_from_height, center_of_mass
from .foot_model import FootModel, contact_weight, foot_model, plantar_shape, sample_speeds, sole_samples
from .pad_params import DEFAULT_PLANTAR_REGIONS, PadModelParams, PlantarRegion, parameter_table
from .pad_placement import PadPlacement, estimate_floor, estimate_placement, foot_tracks, lowpass
from .pad_sensor import as_rng, readout, readout_sparse, render_forces, sensor_pattern, sensor_readout
from .plantar_load import clip_to_hull, com_dynamics, load_split, shrink_dynamic, spread_two_segments, tilt_to_cop

__all__ = [
    "PlantarRegion",
    "DEFAULT_PLANTAR_REGIONS",
    "PadModelParams",
    "PadPlacement",
    "PadSimulation",
    "FootModel",
    "simulate_pad",
    "estimate_floor",
    "estimate_placement",
    "com_dynamics",
    "lowpass",
    "contact_weight",
    "plantar_shape",
    "foot_model",
    "sole_samples",
    "clip_to_hull",
    "load_split",
    "tilt_to_cop",
    "render_forces",
    "sensor_readout",
    "foot_tracks",
    "parameter_table",
    "SOLE_SITES",
]


@dataclass(frozen=True, eq=False)
class PadSimulation:
    """A simulated pad recording and its ground truth, per pad frame.

    Attributes
    ----------
    pressure
        The pad's frames (``uint8``, ``(T, rows, cols)``), timestamps ``i / rate``.
    total_force
        ``(T,)`` vertical ground reaction force (N) of the model, on the pad or not.
    force_on_pad
        ``(T,)`` the part of it that falls on the pad's sensels (before noise).
    cop
        ``(T, 2)`` centre of pressure, pad-world (x, z) metres (NaN without load).
    load_share
        ``(T, 2)`` share of the load on the (left, right) foot, 0 without load.
    heel_contact, forefoot_contact
        ``(T, 2)`` bool per (left, right) foot: heel / metatarsal heads on the floor.
    ankle_xz
        ``(T, 2, 2)`` (left, right) ankle joint on the pad, pad-world (x, z).
    com
        ``(T, 3)`` the low-passed COM in pad-world coordinates.
    foot_labels
        ``(T, rows, cols)`` int8: which foot loaded each read sensel (0 none,
        1 left, 2 right): where the frame is non-zero, the foot with the
        larger force on the sensel.
    placement
        The motion world -> pad world transform used.
    frames_per_pad, motion_rate
        ``r`` motion frames per pad frame at ``motion_rate`` Hz (the rate
        after any resampling); pad frame ``i`` covers motion frames
        ``[i r, (i + 1) r)``.
    body_mass
        kg used.
    """

    pressure: PressureSequence
    total_force: np.ndarray
    force_on_pad: np.ndarray
    cop: np.ndarray
    load_share: np.ndarray
    heel_contact: np.ndarray
    forefoot_contact: np.ndarray
    ankle_xz: np.ndarray
    com: np.ndarray
    foot_labels: np.ndarray
    placement: PadPlacement
    frames_per_pad: int
    motion_rate: float
    body_mass: float
    params: PadModelParams = field(default_factory=PadModelParams)

    def __len__(self) -> int:
        return len(self.pressure)

    @property
    def spec(self) -> PadSpec:
        return self.pressure.spec

    def ankle_cells(self) -> np.ndarray:
        """``(T, 2, 2)`` (left, right) ankle as continuous (row, col) pad cells."""
        r, c = self.spec.world_to_cell(self.ankle_xz[..., 0], self.ankle_xz[..., 1])
        return np.stack([r, c], axis=-1)

    def cop_cells(self) -> np.ndarray:
        """``(T, 2)`` COP as continuous (row, col) pad cells."""
        r, c = self.spec.world_to_cell(self.cop[:, 0], self.cop[:, 1])
        return np.stack([r, c], axis=-1)



def _interp(a: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``a`` (T, ...) at fractional frame indices ``u``."""
    T = a.shape[0]
    u = np.clip(u, 0.0, T - 1)
    i0 = np.minimum(np.floor(u).astype(int), max(T - 2, 0))
    i1 = np.minimum(i0 + 1, T - 1)
    w = (u - i0).reshape((-1,) + (1,) * (a.ndim - 1))
    return (1.0 - w) * a[i0] + w * a[i1]



def simulate_pad(motion: Motion, spec: PadSpec = PAPER_PAD, params: PadModelParams | None = None,
                 rng=None, placement: PadPlacement | None = None, engine: str = "compiled") -> PadSimulation:
    """Simulate the pressure pad under a motion (module docstring: the stages).

    Parameters
    ----------
    motion
        Any motion whose skeleton has the sole sites ``heel_l/r``,
        ``ball_l/r``, ``toetip_l/r``, a :class:`~footsee.skeleton.FootGeometry`
        and the common joint roles (for the segment table).
    spec
        The pad (default :data:`~footsee.pressure.PAPER_PAD`, 64 x 80, 12.7 mm, 12 Hz).
    params
        Model parameters.
    rng
        Seed or ``numpy.random.Generator`` for the sensor noise; ``None`` is
        seed 0 (the output is deterministic given the seed).
    placement
        Motion world -> pad world; ``None`` estimates it
        (:func:`estimate_placement`). Pass one placement to keep several takes
        of a performer in one frame, or :meth:`PadPlacement.identity`.
    engine
        ``"compiled"`` (default): stages 3-5 per instant in compiled loops
        (:mod:`~footsee.synth.pad_kernel`); ``"reference"``: the numpy stages,
        the reference the compiled path is tested against (forces to ~1e-12
        relative, identical frames on the default data).

    Returns
    -------
    PadSimulation
    """
    params = params or PadModelParams()
    if engine not in _ENGINES:
        raise ValidationError(f"simulate_pad: engine must be one of {', '.join(_ENGINES)}, got {engine!r}")
    if not isinstance(motion, Motion):
        raise ValidationError(f"simulate_pad: expected a Motion, got {type(motion).__name__}")
    motion, r = _on_pad_clock(motion, spec)
    T = motion.n_frames
    n_pad = T // r
    if n_pad < 1:
        raise ValidationError(
            f"simulate_pad: motion {motion.name!r} has {T} frames, fewer than one pad frame ({r} frames)")
    sk = motion.skeleton
    rate = motion.rate
    height = body_height(sk)
    mass = float(params.body_mass) if params.body_mass is not None else body_mass_from_height(height)

    # -- placement and forces at the motion rate -------------------------------
    P, S, A, placement = foot_tracks(motion, placement, spec, params)
    com = center_of_mass(P, sk)
    force, cop_pend, com_f = com_dynamics(com, rate, mass, params)
    site_vel = np.gradient(lowpass(S, rate, params.sole_velocity_cutoff_hz), 1.0 / rate, axis=0) \
        if T >= 2 else np.zeros_like(S)

    # -- instants, chunk by chunk (bounded memory on long takes) ------------------
    foot = foot_model(sk, spec.pitch * params.sample_spacing, params)
    gen = as_rng(rng)
    gain, dead = sensor_pattern(spec, params, gen)
    n_sub = int(params.subframes)
    parts = []
    for p0 in range(0, n_pad, _CHUNK):
        p1 = min(n_pad, p0 + _CHUNK)
        k = np.arange(n_sub)
        u = (np.arange(p0, p1)[:, None] * r + (k[None, :] + 0.5) * r / n_sub - 0.5).ravel()
        ins = _Instants.at(u, S, A, site_vel, force, cop_pend, com_f)
        parts.append(_ENGINES[engine](foot, spec, params, ins, p1 - p0, n_sub, gain, dead, gen))
    out = {key: np.concatenate([pt[key] for pt in parts]) for key in parts[0]}
    pressure = PressureSequence(out["levels"], np.arange(n_pad, dtype=float) / spec.rate, spec)
    return PadSimulation(
        pressure=pressure,
        total_force=out["total_force"],
        force_on_pad=out["force_on_pad"],
        cop=out["cop"],
        load_share=out["load_share"],
        heel_contact=out["heel_contact"],
        forefoot_contact=out["forefoot_contact"],
        ankle_xz=out["ankle_xz"],
        com=out["com"],
        foot_labels=out["labels"],
        placement=placement,
        frames_per_pad=r,
        motion_rate=float(rate),
        body_mass=mass,
        params=params,
    )


def _on_pad_clock(motion: Motion, spec: PadSpec) -> tuple[Motion, int]:
    """The motion at a whole number ``r`` of frames per pad frame (resampled, with a warning, if not)."""
    ratio = motion.rate / spec.rate
    r = int(round(ratio))
    if r < 1 or abs(ratio - r) > 1e-6:
        n = max(1, int(math.ceil(ratio - 1e-9)))
        new_rate = n * spec.rate
        warnings.warn(
            f"simulate_pad: motion rate {motion.rate:g} Hz is not a multiple of the pad rate "
            f"{spec.rate:g} Hz; resampling the motion to {new_rate:g} Hz ({n} frames per pad frame)",
            UserWarning, stacklevel=3)
        return motion.resample(new_rate), n
    return motion, r


#: Pad frames rendered at once (bounds memory: ~P x 2 x 3 floats per instant).
_CHUNK = 256


@dataclass(frozen=True, eq=False)
class _Instants:
    """The inputs of stages 3-5 at the instants ``u`` (motion-frame units), interpolated."""

    S: np.ndarray  # (N, 2, 3, 3) sole sites
    A: np.ndarray  # (N, 2, 3) ankles
    V: np.ndarray  # (N, 2, 3, 3) site velocities
    F: np.ndarray  # (N,) pendulum force
    P: np.ndarray  # (N, 2) pendulum COP
    C: np.ndarray  # (N, 2) COM (x, z)
    com: np.ndarray  # (N, 3) COM

    @classmethod
    def at(cls, u, S, A, site_vel, force, cop_pend, com_f) -> "_Instants":
        com = _interp(com_f, u)
        return cls(_interp(S, u), _interp(A, u), _interp(site_vel, u), _interp(force, u), _interp(cop_pend, u),
                   _interp(com_f[:, [0, 2]], u), com)


def _render_chunk(foot, spec, params, ins, n_pad, n_sub, gain, dead, gen):
    """The numpy stages 3-5 (the reference): contact, load and the dense sensor readout."""
    N = ins.F.size
    # -- sole samples and contact ------------------------------------------------
    X = sole_samples(foot, ins.S, ins.A)  # (N, 2, P, 3)
    spd = sample_speeds(foot, ins.V)  # (N, 2, P)
    c = contact_weight(X[..., 1], spd, params)  # (N, 2, P)
    w = foot.base[None, None, :] * c
    xz = X[..., [0, 2]]
    strength = c.max(axis=-1)  # (N, 2)
    Fi = ins.F * strength.max(axis=-1)

    # -- support polygon and load split -------------------------------------------
    W = w.sum(axis=-1)
    centres = np.matmul(w[:, :, None, :], xz)[:, :, 0] / np.where(W > 0, W, 1.0)[..., None]
    centres = np.where((W > 0)[..., None], centres, xz.mean(axis=2))
    hv = foot.hull
    hverts = xz[:, :, hv]  # (N, 2, K, 2)
    # shrink the sole's hull towards each foot's support centre by the margin
    dv = hverts - centres[:, :, None, :]
    dn = np.linalg.norm(dv, axis=-1, keepdims=True)
    hverts = centres[:, :, None, :] + dv * np.clip(1.0 - params.support_margin / np.where(dn > 0, dn, 1.0), 0.0, None)
    hact = c[:, :, hv] >= params.support_contact  # (N, 2, K)
    # The toes bear load through the toe flexors only: while any other part of
    # the sole is down they do not extend the support polygon (the COP reaches
    # the hallux only at toe-off, when the metatarsal heads have lifted).
    toe_v = foot.part[hv] == 3
    rest_down = (hact & ~toe_v).any(axis=-1, keepdims=True)
    hact = hact & ~(toe_v & rest_down)
    K = hv.size
    p_clip = clip_to_hull(ins.P, hverts.reshape(N, 2 * K, 2), hact.reshape(N, 2 * K))
    # lever arms: the nearest point of each foot's support to the COP
    near = clip_to_hull(np.repeat(p_clip, 2, axis=0), hverts.reshape(N * 2, K, 2),
                        hact.reshape(N * 2, K)).reshape(N, 2, 2)
    near = np.where(hact.any(axis=-1)[..., None], near, centres)
    share = load_split(p_clip, near, strength)
    # Each foot's COP: its support centre shifted by the COP's offset from the
    # share-weighted centre, so that sum_f share_f target_f = p exactly (single
    # support: the target is p itself).
    q = np.einsum("nf,nfi->ni", share, centres)
    # The dynamic part d = p - x_c of each foot's offset is weighed against the
    # foot's support spread (shrink_dynamic); the quasi-static part is kept.
    d_i = p_clip - ins.C
    targets = centres + (ins.C - q)[:, None, :] + shrink_dynamic(d_i, centres, w, xz, params)
    ft = clip_to_hull(targets.reshape(N * 2, 2), hverts.reshape(N * 2, K, 2),
                      hact.reshape(N * 2, K)).reshape(N, 2, 2)
    frac, cen = spread_two_segments(foot, params, w, c, xz, ft)
    foot_force = Fi[:, None] * share  # (N, 2)
    sample_force = foot_force[..., None] * frac  # (N, 2, P)

    # -- render, average subframes, sensor ------------------------------------------
    Pn = foot.s.size
    fidx = np.broadcast_to((np.arange(N) // n_sub)[:, None, None], (N, 2, Pn)).ravel()
    layer = np.broadcast_to(np.array([0, 1])[None, :, None], (N, 2, Pn)).ravel()
    grid = render_forces(xz.reshape(-1, 2), sample_force.ravel(), fidx, n_pad, spec, 2, layer) / n_sub
    kpa = grid / spec.sensel_area / 1000.0  # (n_pad, 2, rows, cols)
    total_kpa = kpa.sum(axis=1)
    levels = readout(total_kpa, spec, params, gain, dead, gen)
    labels = np.where(kpa[:, 0] >= kpa[:, 1], 1, 2)
    labels = np.where((levels > 0) & (total_kpa > 0), labels, 0).astype(np.int8)

    def region_contact(part):
        bw = foot.base * (foot.part == part)
        return (c @ bw) / bw.sum()

    region = np.stack([region_contact(0), region_contact(2)], axis=-1)  # (N, 2, heel / forefoot)
    out = _ground_truth(Fi, share, cen, region, ins, n_pad, n_sub, params)
    out.update(levels=levels, labels=labels, force_on_pad=grid.sum(axis=(1, 2, 3)))
    return out


def _render_chunk_compiled(foot, spec, params, ins, n_pad, n_sub, gain, dead, gen):
    """Stages 3-5 by :func:`~footsee.synth.pad_kernel.render_instants`, then the sparse sensor readout."""
    from .pad_kernel import foot_arrays, render_instants  # numba loads on first use only

    N = ins.F.size
    fa = foot_arrays(foot)
    Pn = fa[0].shape[1]
    prm = np.array([params.contact_full_height, params.contact_zero_height, params.contact_full_speed,
                    params.contact_zero_speed, params.support_margin, params.support_contact,
                    params.cop_error_static, params.cop_error_dynamic, params.tilt_iterations], dtype=float)
    grid = (int(spec.rows), int(spec.cols), float(spec.x0), float(spec.z0), float(spec.pitch))
    region_w = np.stack([foot.base * (foot.part == 0), foot.base * (foot.part == 2)]).astype(float)
    Fi, share, cen, region = np.empty(N), np.empty((N, 2)), np.empty((N, 2, 2)), np.empty((N, 2, 2))
    cap = n_pad * min(spec.rows * spec.cols, 2 * Pn * n_sub)
    frame, cell, g = np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty((cap, 2))
    m = render_instants(np.ascontiguousarray(ins.S), np.ascontiguousarray(ins.A), np.ascontiguousarray(ins.V),
                        np.ascontiguousarray(ins.F), np.ascontiguousarray(ins.P), np.ascontiguousarray(ins.C),
                        n_sub, fa, prm, grid, region_w, Fi, share, cen, region, frame, cell, g)
    frame, cell, g = frame[:m], cell[:m], g[:m] / n_sub
    kpa = g / spec.sensel_area / 1000.0  # (M, 2)
    total_kpa = kpa[:, 0] + kpa[:, 1]
    levels = readout_sparse(n_pad, frame, cell, total_kpa, spec, params, gain, dead, gen)
    read = levels.reshape(n_pad, -1)[frame, cell] > 0
    labels = np.zeros((n_pad, spec.rows * spec.cols), np.int8)
    labels[frame[read], cell[read]] = np.where(kpa[read, 0] >= kpa[read, 1], 1, 2)
    labels = labels.reshape(levels.shape)
    out = _ground_truth(Fi, share, cen, region, ins, n_pad, n_sub, params)
    out.update(levels=levels, labels=labels,
               force_on_pad=np.bincount(frame, weights=g[:, 0] + g[:, 1], minlength=n_pad))
    return out


def _ground_truth(Fi, share, cen, region, ins, n_pad, n_sub, params) -> dict:
    """Per pad frame: force, COP, load share, contact flags, ankles and COM (subframes averaged)."""
    def per_pad(a):
        return a.reshape((n_pad, n_sub) + a.shape[1:]).mean(axis=1)

    cop_inst = np.einsum("nf,nfi->ni", share, cen)
    Fw = Fi.reshape(n_pad, n_sub)
    Fsum = Fw.sum(axis=1)
    Fs = np.where(Fsum > 0, Fsum, 1.0)[:, None]
    cop = np.einsum("ts,tsi->ti", Fw, cop_inst.reshape(n_pad, n_sub, 2)) / Fs
    cop = np.where((Fsum > 0)[:, None], cop, np.nan)
    sh = np.einsum("ts,tsf->tf", Fw, share.reshape(n_pad, n_sub, 2)) / Fs
    sh = np.where((Fsum > 0)[:, None], sh, 0.0)
    return {
        "total_force": per_pad(Fi),
        "cop": cop,
        "load_share": sh,
        "heel_contact": per_pad(region[..., 0]) >= params.flag_fraction,
        "forefoot_contact": per_pad(region[..., 1]) >= params.flag_fraction,
        "ankle_xz": per_pad(ins.A[..., [0, 2]]),
        "com": per_pad(ins.com),
    }


#: The implementations of stages 3-5, by ``simulate_pad``'s ``engine``.
_ENGINES = {"compiled": _render_chunk_compiled, "reference": _render_chunk}
