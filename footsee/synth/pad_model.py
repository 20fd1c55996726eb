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
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, fields

import numpy as np
from scipy.signal import butter, sosfiltfilt
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from ..errors import ValidationError
from ..motion import Motion
from ..pressure import PAPER_PAD, PadSpec, PressureSequence
from ..skeleton import Skeleton, forward_kinematics, site_positions
from .anthropometry import body_height, body_mass_from_height, center_of_mass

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

#: Site names of the sole, per side: heel, ball (metatarsal heads), toe tip.
SOLE_SITES = ("heel", "ball", "toetip")
_SIDES = ("l", "r")


# ---------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class PlantarRegion:
    """One smooth bump of the plantar pressure shape, in the foot's frame.

    ``s`` is the position along the foot from the heel (fraction of foot
    length), ``u`` across it (fraction of the foot width, positive medial),
    ``half_length`` / ``half_width`` the bump's semi-axes in the same units,
    ``amplitude`` its relative peak. ``part`` groups regions for the contact
    flags: ``"heel"``, ``"midfoot"``, ``"forefoot"`` or ``"toes"``.
    """

    name: str
    s: float
    u: float
    half_length: float
    half_width: float
    amplitude: float
    part: str


#: The plantar shape: heel, lateral midfoot band, three metatarsal-head bumps,
#: hallux, lesser toes. Positions from foot anatomy as fractions of foot length
#: (heel pad centre ~14 %, metatarsal heads at 72-73 % medially and ~65 %
#: laterally -- the metatarsal parabola puts the 5th head ~2.5 cm proximal of
#: the 1st --, hallux ~91 %), widths as fractions of the forefoot width (heel
#: breadth about 0.62 of the ball breadth; the lateral midfoot band 0.42, i.e.
#: a plantar arch index midfoot/heel width of 0.68, the adult mean of Staheli,
#: Chew & Corbett 1987, JBJS 69-A:426). Relative amplitudes: heel and central
#: metatarsal heads highest, midfoot low (it bears ~8 % of the standing load,
#: Cavanagh, Rodgers & Iiboshi 1987, Foot & Ankle 7:262), hallux ~0.7 and the
#: lesser toes ~0.35 of the heel (barefoot walking peak pressures, e.g.
#: Hughes et al. 1991, Clin Biomech 6:14). Assumptions within those ranges, not
#: fitted to MUN104 (which validates them, tests/test_pad_validation.py).
DEFAULT_PLANTAR_REGIONS: tuple[PlantarRegion, ...] = (
    PlantarRegion("heel", 0.14, 0.00, 0.14, 0.31, 1.00, "heel"),
    PlantarRegion("midfoot_lateral", 0.45, -0.28, 0.20, 0.21, 0.25, "midfoot"),
    PlantarRegion("mth1", 0.72, 0.27, 0.075, 0.19, 0.80, "forefoot"),
    PlantarRegion("mth2_3", 0.73, 0.02, 0.080, 0.20, 1.00, "forefoot"),
    PlantarRegion("mth4_5", 0.655, -0.28, 0.080, 0.19, 0.70, "forefoot"),
    PlantarRegion("hallux", 0.91, 0.26, 0.070, 0.16, 0.70, "toes"),
    PlantarRegion("lesser_toes", 0.87, -0.13, 0.060, 0.25, 0.35, "toes"),
)


def _p(default, unit, source):
    return field(default=default, metadata={"unit": unit, "source": source})


@dataclass(frozen=True)
class PadModelParams:
    """Every parameter of the pad simulator, with its unit and source.

    ``parameter_table()`` lists name, value, unit and source of each. In
    short: *body* (mass, gravity), *filtering* (COM cutoff 6 Hz after
    Winter 2009), *placement* (robust floor), *contact* (soft ramps on sole
    height and speed), *plantar shape* (:data:`DEFAULT_PLANTAR_REGIONS`),
    *load* (support margin, two-segment Winkler spread), *sampling* and *sensor* (noise, dead sensels).
    """

    # -- body ----------------------------------------------------------------
    body_mass: float | None = _p(
        None, "kg", "the performer's body mass; the session builders pass Subject.mass. None: "
        "derived from the skeleton's height at BMI 22.9 kg/m^2 (70 kg at 1.75 m, a typical adult; "
        "assumption), as for real takes, which carry no mass")
    gravity: float = _p(9.81, "m/s^2", "standard gravity")
    # -- COM filtering ---------------------------------------------------------
    com_cutoff_hz: float = _p(
        6.0, "Hz", "Winter 2009, Biomechanics and Motor Control, §3.4: ~6 Hz for "
        "gait kinematics before differentiation")
    com_filter_order: int = _p(
        2, "-", "Butterworth order per pass; run forwards and backwards (zero phase, "
        "4th order overall), Winter 2009 §3.4")
    sole_velocity_cutoff_hz: float = _p(
        12.0, "Hz", "low-pass of the sole sites before taking their speed: above the "
        "6 Hz gait content, below marker jitter (assumption)")
    # -- placement ---------------------------------------------------------------
    floor_slow_speed: float = _p(
        0.15, "m/s", "a sole site counts for the floor estimate when slower than this "
        "(a planted foot; assumption)")
    floor_band: float = _p(
        0.01, "m", "floor = densest band of this width of the per-frame lowest slow "
        "sole site (a mode: robust to sites dipping in squats and to steps; assumption)")
    placement_seconds: float = _p(
        0.5, "s", "initial facing and foot centre are averaged over the first this "
        "many seconds (assumption)")
    cop_inclination_limit_deg: float = _p(
        6.0, "deg", "smooth limit on the pendulum's dynamic COP term d = -h a/(g + a_y): "
        "|d| <= L = h tan(limit), d' = L tanh(|d| / L) d/|d|. The point-mass relation ignores "
        "the rate of change of angular momentum, and mocap COM accelerations are noisy: on the "
        "Bandai walk the raw term (|d| up to ~0.3 m, ~18 deg) runs the single-support COP toe -> "
        "heel -> toe, at 12 deg still partly so, at 6 deg it rolls heel to toe like F-Scan. Real "
        "walking reaches ~10-15 deg only briefly near heel strike and toe-off (Lee & Chou 2006, "
        "Arch Phys Med Rehabil 87:569). Calibrated on the Bandai walk (stated); quiet-standing "
        "sway (|d| ~ 1-3 mm, < 0.2 deg) is unaffected. 90 = the pure relation")
    cop_error_static: float = _p(
        0.01, "m", "error of the pendulum COP in statics (segment-table COM errors ~1 cm; "
        "assumption): weighs it against the foot's contact prior")
    cop_error_dynamic: float = _p(
        0.5, "-", "error of the pendulum COP growing with its dynamic term, e = e0 + k |d| "
        "(angular momentum and mocap acceleration errors; the Bandai walk's |d| ~ 0.3 m "
        "would put the single-support COP outside the foot; assumption)")
    # -- contact -------------------------------------------------------------------
    contact_full_height: float = _p(
        0.005, "m", "sole points at most this high are in full contact (heel-pad "
        "compression under load ~5-10 mm; the brief's 5 mm)")
    contact_zero_height: float = _p(
        0.025, "m", "no contact above this height (the brief's ~2-3 cm; a swing foot "
        "clears the floor by ~1-2 cm at mid-swing, Winter 1992)")
    contact_full_speed: float = _p(
        0.3, "m/s", "sole points slower than this are fully in contact (assumption; "
        "mocap foot-contact detectors use 0.2-0.5 m/s)")
    contact_zero_speed: float = _p(
        1.2, "m/s", "no contact above this speed: a fast foot skimming the floor does "
        "not load it (assumption)")
    support_contact: float = _p(
        0.5, "-", "a sole hull vertex belongs to the support polygon when its contact "
        "weight is at least this")
    midtarsal_split: float = _p(
        0.55, "L", "the foot bends at the midtarsal (Chopart-Lisfranc) joints, ~45-60 % "
        "of the foot length from the heel: behind is the rearfoot plate (heel, lateral "
        "midfoot), in front the forefoot plate (metatarsal heads, toes); they share the "
        "foot's load by the lever rule (assumption: a two-segment foot)")
    support_margin: float = _p(
        0.025, "m", "the COP stays this far inside the contacting sole's hull (the hull is "
        "shrunk towards each support's centre): load passes through the bones, whose "
        "plantar prominences (calcaneal tuberosity, metatarsal heads) lie ~2.5-3 cm inside "
        "the skin outline, and the heel pad spreads it; a COP on the very edge would need "
        "unbounded pressure (with 1.5 cm the Bandai walk's heel strikes reach ~1 MPa, far "
        "above barefoot heel peaks of ~0.3-0.6 MPa; assumption)")
    flag_fraction: float = _p(
        0.3, "-", "heel (forefoot) contact flag: the base-weighted mean contact of "
        "the heel (metatarsal-head) region is at least this")
    # -- plantar shape -------------------------------------------------------------
    plantar_regions: tuple[PlantarRegion, ...] = _p(
        DEFAULT_PLANTAR_REGIONS, "-", "see DEFAULT_PLANTAR_REGIONS (anatomy; Cavanagh "
        "et al. 1987; Hughes et al. 1991)")
    bump_exponent: float = _p(
        0.5, "-", "bump profile (1 - r^2)^k: k = 1/2 is the Hertzian contact "
        "pressure of an elastic body on a plane (sharp footprint edge)")
    # -- load ------------------------------------------------------------------------
    tilt_iterations: int = _p(12, "-", "active-set iterations of the Winkler load spread "
                                       "(tilt_to_cop; converges in 2-5)")
    # -- sampling ------------------------------------------------------------------
    sample_spacing: float = _p(
        1.0 / 3.0, "pitch", "sole sample spacing as a fraction of the sensel pitch "
        "(3 x 3 supersampling of each sensel)")
    subframes: int = _p(
        1, "-", "instants averaged per pad frame: 1 = snapshot at the interval centre "
        "(a scanning pad samples each sensel once); r = mean over the interval")
    # -- sensor ----------------------------------------------------------------------
    gain_sd: float = _p(
        0.05, "-", "fixed-pattern gain spread per sensel (XSensor quotes +-5-10 % "
        "accuracy; assumption)")
    noise_mult_sd: float = _p(0.03, "-", "frame-to-frame multiplicative noise (assumption)")
    noise_add_kpa: float = _p(
        0.3, "kPa", "additive noise; well below the 2 kPa threshold so unloaded "
        "sensels stay 0 (assumption)")
    dead_fraction: float = _p(0.0, "-", "fraction of dead (always 0) sensels")

    def __post_init__(self) -> None:
        if self.body_mass is not None and not (self.body_mass > 0):
            raise ValidationError(f"PadModelParams: body_mass must be positive, got {self.body_mass!r}")
        if not (0 <= self.contact_full_height < self.contact_zero_height):
            raise ValidationError("PadModelParams: need 0 <= contact_full_height < contact_zero_height")
        if not (0 <= self.contact_full_speed < self.contact_zero_speed):
            raise ValidationError("PadModelParams: need 0 <= contact_full_speed < contact_zero_speed")
        if not (0 < self.cop_inclination_limit_deg <= 90):
            raise ValidationError("PadModelParams: cop_inclination_limit_deg must be in (0, 90]")
        if not (0 < self.sample_spacing <= 1):
            raise ValidationError("PadModelParams: sample_spacing must be in (0, 1] sensel pitches")
        if int(self.subframes) < 1:
            raise ValidationError("PadModelParams: subframes must be >= 1")
        if not (0 <= self.dead_fraction <= 1):
            raise ValidationError("PadModelParams: dead_fraction must be in [0, 1]")
        for name in ("gain_sd", "noise_mult_sd", "noise_add_kpa"):
            if getattr(self, name) < 0:
                raise ValidationError(f"PadModelParams: {name} must be >= 0")
        if not self.plantar_regions:
            raise ValidationError("PadModelParams: plantar_regions is empty")

    def with_(self, **changes) -> "PadModelParams":
        from dataclasses import replace
        return replace(self, **changes)


def parameter_table(params: PadModelParams | None = None) -> list[dict]:
    """Rows ``{name, value, unit, source}`` for every parameter."""
    params = params or PadModelParams()
    rows = []
    for f in fields(params):
        v = getattr(params, f.name)
        if f.name == "plantar_regions":
            v = ", ".join(r.name for r in v)
        rows.append({"name": f.name, "value": v, "unit": f.metadata.get("unit", ""),
                     "source": f.metadata.get("source", "")})
    return rows


# ---------------------------------------------------------------------------
# Placement
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class PadPlacement:
    """Where a take stands on the pad: motion world -> pad world.

    ``pad = R_y(-yaw) (p - (ox, floor, oz)) + (x0, 0, z0)``: the take's facing
    ``yaw`` (radians about +Y, 0 = facing +Z) is turned to +Z, the motion-world
    point ``origin = (ox, oz)`` lands on the pad centre ``(x0, z0)`` and the
    floor height ``floor`` goes to ``y = 0``.
    """

    yaw: float = 0.0
    origin: tuple[float, float] = (0.0, 0.0)
    floor: float = 0.0
    pad_centre: tuple[float, float] = (0.0, 0.0)

    @classmethod
    def identity(cls, spec: PadSpec = PAPER_PAD) -> "PadPlacement":
        """No turn, no shift, floor at 0: the motion world's (x0, z0) is the pad centre."""
        return cls(0.0, (float(spec.x0), float(spec.z0)), 0.0, (float(spec.x0), float(spec.z0)))

    def _rot(self) -> np.ndarray:
        c, s = math.cos(-self.yaw), math.sin(-self.yaw)
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    def matrix(self) -> np.ndarray:
        """The 4 x 4 homogeneous transform motion world -> pad world."""
        R = self._rot()
        o = np.array([self.origin[0], self.floor, self.origin[1]])
        c = np.array([self.pad_centre[0], 0.0, self.pad_centre[1]])
        M = np.eye(4)
        M[:3, :3] = R
        M[:3, 3] = c - R @ o
        return M

    def apply(self, points) -> np.ndarray:
        """Motion-world points ``(..., 3)`` in pad-world coordinates."""
        p = np.asarray(points, dtype=float)
        M = self.matrix()
        return p @ M[:3, :3].T + M[:3, 3]

    def inverse(self, points) -> np.ndarray:
        """Pad-world points ``(..., 3)`` back in the motion world."""
        p = np.asarray(points, dtype=float)
        M = self.matrix()
        return (p - M[:3, 3]) @ M[:3, :3]

    def is_identity(self, tol: float = 1e-9) -> bool:
        return bool(np.allclose(self.matrix(), np.eye(4), atol=tol))


def _sole_site_indices(skeleton: Skeleton) -> np.ndarray:
    """(2, 3) site indices: side (l, r) x (heel, ball, toetip)."""
    try:
        return np.array([[skeleton.site_index(f"{n}_{s}") for n in SOLE_SITES] for s in _SIDES])
    except KeyError as e:
        raise ValidationError(
            f"simulate_pad: skeleton {skeleton.name!r} lacks a sole site ({e}); it needs "
            "heel_l/r, ball_l/r and toetip_l/r"
        ) from None


def lowpass(x: np.ndarray, rate: float, cutoff: float, order: int = 2) -> np.ndarray:
    """Zero-phase Butterworth low-pass along axis 0 (forwards-backwards, odd padding).

    Short signals (fewer than 4 samples) and cutoffs at or above Nyquist pass
    unchanged.
    """
    x = np.asarray(x, dtype=float)
    T = x.shape[0]
    if T < 4 or cutoff >= 0.5 * rate:
        return x.copy()
    sos = butter(int(order), cutoff / (0.5 * rate), output="sos")
    padlen = min(3 * (2 * len(sos) + 1), T - 1)
    return sosfiltfilt(sos, x, axis=0, padtype="odd", padlen=padlen)


def _speeds(points: np.ndarray, rate: float, cutoff: float | None) -> np.ndarray:
    """Speed ``(T, ...)`` of points ``(T, ..., 3)`` (central differences, optional low-pass)."""
    p = points if cutoff is None else lowpass(points, rate, cutoff)
    if p.shape[0] < 2:
        return np.zeros(p.shape[:-1])
    v = np.gradient(p, 1.0 / rate, axis=0)
    return np.linalg.norm(v, axis=-1)


def estimate_floor(sole_heights: np.ndarray, sole_speeds: np.ndarray,
                   params: PadModelParams | None = None) -> float:
    """Robust floor height of a take from its sole sites.

    Per frame, the lowest sole site among those slower than
    ``params.floor_slow_speed`` (planted); the floor is the median of the
    densest band of width ``params.floor_band`` of these per-frame lows (a
    mode). A raw minimum would follow the sites that dip below the floor
    (real foot joints do in squats); a mean or a plain percentile would be
    pulled by steps, hops and takes that start mid-step. Frames with no slow
    site are ignored; with none at all, every frame's lowest site counts.

    Parameters
    ----------
    sole_heights, sole_speeds
        ``(T, S)`` heights (m) and speeds (m/s) of the sole sites.
    """
    params = params or PadModelParams()
    h = np.asarray(sole_heights, dtype=float)
    v = np.asarray(sole_speeds, dtype=float)
    if h.ndim != 2 or h.shape != v.shape or h.shape[0] == 0:
        raise ValidationError(f"estimate_floor: heights and speeds must be equal (T, S) arrays, got {h.shape}, {v.shape}")
    slow = v < params.floor_slow_speed
    low = np.where(slow, h, np.inf).min(axis=1)
    vals = low[np.isfinite(low)]
    if vals.size == 0:
        vals = h.min(axis=1)
    vals = np.sort(vals)
    ends = np.searchsorted(vals, vals + params.floor_band, side="right")
    counts = ends - np.arange(vals.size)
    i = int(np.argmax(counts))  # first (lowest) densest band
    return float(np.median(vals[i:ends[i]]))


def estimate_placement(motion: Motion, spec: PadSpec = PAPER_PAD, params: PadModelParams | None = None,
                       positions: np.ndarray | None = None, sites: np.ndarray | None = None) -> PadPlacement:
    """Put a take on the pad as a performer stands on it.

    * floor: :func:`estimate_floor` of the sole sites;
    * facing: the hips' left-right axis ``hip_l - hip_r`` averaged over the
      first ``params.placement_seconds`` (forward = left x up); without hip
      roles, the feet's heel -> toe-tip direction;
    * centre: the mean of the two feet's centres (heel-toe-tip midpoints) over
      the same frames goes to the pad centre.

    A procedural motion on the common skeleton standing at the origin facing
    +Z gets yaw 0, floor 0 and a shift of a quarter foot length backwards (its
    ankles are at z = 0, its feet's centres 0.25 L in front).

    ``positions`` / ``sites`` (world joint and site positions) may be passed
    to avoid recomputing forward kinematics.
    """
    params = params or PadModelParams()
    sk = motion.skeleton
    if positions is None or sites is None:
        positions, rw = motion.fk()
        sites = site_positions(sk, positions, rw)
    idx = _sole_site_indices(sk)
    sole = sites[:, idx.ravel()]  # (T, 6, 3)
    speeds = _speeds(sole, motion.rate, params.sole_velocity_cutoff_hz)
    floor = estimate_floor(sole[..., 1], speeds, params)
    n0 = max(1, min(motion.n_frames, int(round(params.placement_seconds * motion.rate))))
    if sk.has_role("hip_l") and sk.has_role("hip_r"):
        left = positions[:n0, sk.role("hip_l")] - positions[:n0, sk.role("hip_r")]
        left = left.mean(axis=0)
        fwd = np.cross(left, [0.0, 1.0, 0.0])
    else:
        s = sites[:n0][:, idx]  # (n0, 2, 3, 3)
        fwd = (s[:, :, 2] - s[:, :, 0]).mean(axis=(0, 1))
    fwd[1] = 0.0
    if np.linalg.norm(fwd) < 1e-9:
        yaw = 0.0
    else:
        yaw = float(math.atan2(fwd[0], fwd[2]))
    s = sites[:n0][:, idx]  # (n0, 2, 3, 3)
    centre = (0.5 * (s[:, :, 0] + s[:, :, 2])).mean(axis=(0, 1))
    return PadPlacement(yaw, (float(centre[0]), float(centre[2])), floor, (float(spec.x0), float(spec.z0)))


# ---------------------------------------------------------------------------
# Forces
# ---------------------------------------------------------------------------

def com_dynamics(com: np.ndarray, rate: float, mass: float, params: PadModelParams | None = None):
    """Vertical ground reaction force and the inverted-pendulum COP from a COM path.

    The COM (pad world, floor at y = 0) is low-passed (:func:`lowpass`,
    ``params.com_cutoff_hz``) and differentiated twice (central differences).
    Then (e.g. Winter 2009 §5; Hof, Gazendam & Sinke 2005 J Biomech 38:1)::

        F = m (g + ÿ_c)            floored at 0
        p = x_c + d,  d = -h ẍ_c / (g + ÿ_c)   h = y_c (height above the floor)

    for x in (x, z), with the dynamic term ``d`` smoothly limited to
    ``L = h tan(params.cop_inclination_limit_deg)`` (``L tanh(|d| / L)``; see
    that parameter). Where ``g + ÿ_c <= 0`` (free fall) the COP is the COM's
    ground projection.

    Returns
    -------
    force : (T,) N
    cop : (T, 2) pad-world (x, z), metres
    com_filtered : (T, 3)
    """
    params = params or PadModelParams()
    c = np.asarray(com, dtype=float)
    if c.ndim != 2 or c.shape[1] != 3:
        raise ValidationError(f"com_dynamics: com must be (T, 3), got {c.shape}")
    cf = lowpass(c, rate, params.com_cutoff_hz, params.com_filter_order)
    if c.shape[0] >= 3:
        acc = np.gradient(np.gradient(cf, 1.0 / rate, axis=0, edge_order=2), 1.0 / rate, axis=0, edge_order=2)
    else:
        acc = np.zeros_like(cf)
    g = params.gravity
    denom = g + acc[:, 1]
    force = np.maximum(mass * denom, 0.0)
    safe = np.where(denom > 1e-6, denom, 1.0)
    h = np.maximum(cf[:, 1], 0.0)
    d = -(h / safe)[:, None] * acc[:, [0, 2]]
    if params.cop_inclination_limit_deg < 90.0:
        lim = np.maximum(h, 1e-6)[:, None] * math.tan(math.radians(params.cop_inclination_limit_deg))
        nd = np.linalg.norm(d, axis=1, keepdims=True)
        d = np.where(nd > 0, d * (lim * np.tanh(nd / lim)) / np.where(nd > 0, nd, 1.0), 0.0)
    cop = cf[:, [0, 2]] + d
    cop = np.where((denom > 1e-6)[:, None], cop, cf[:, [0, 2]])
    return force, cop, cf


# ---------------------------------------------------------------------------
# Contact and the plantar shape
# ---------------------------------------------------------------------------

def _smooth_ramp(x: np.ndarray, full: float, zero: float) -> np.ndarray:
    """1 at ``x <= full``, 0 at ``x >= zero``, smoothstep between."""
    t = np.clip((np.asarray(x, dtype=float) - full) / (zero - full), 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def contact_weight(height, speed, params: PadModelParams | None = None) -> np.ndarray:
    """Soft contact of sole points: a smooth ramp in height times one in speed.

    1 for a point at most ``contact_full_height`` above the floor (below it
    too: sites that dip under the floor are in contact) moving slower than
    ``contact_full_speed``; 0 above ``contact_zero_height`` or faster than
    ``contact_zero_speed``; smoothstep in between.

    >>> contact_weight([0.0, 0.015, 0.05], [0.0, 0.0, 0.0]).round(2)
    array([1. , 0.5, 0. ])
    """
    params = params or PadModelParams()
    return (_smooth_ramp(height, params.contact_full_height, params.contact_zero_height)
            * _smooth_ramp(speed, params.contact_full_speed, params.contact_zero_speed))


def plantar_shape(s, u, regions: tuple[PlantarRegion, ...] = DEFAULT_PLANTAR_REGIONS,
                  exponent: float = 0.5):
    """Relative plantar pressure at foot coordinates (s along, u across, medial +).

    The sum of the regions' bumps ``a (1 - r^2)_+^k`` with
    ``r^2 = ((s - s0) / hl)^2 + ((u - u0) / hw)^2``. Returns ``(shape, part_index)`` where
    ``part_index`` names the region that contributes most (index into
    ``regions``, -1 outside every region).
    """
    s = np.asarray(s, dtype=float)
    u = np.asarray(u, dtype=float)
    total = np.zeros(np.broadcast(s, u).shape)
    best = np.full(total.shape, -1, dtype=int)
    best_val = np.zeros(total.shape)
    for k, r in enumerate(regions):
        r2 = ((s - r.s) / r.half_length) ** 2 + ((u - r.u) / r.half_width) ** 2
        b = r.amplitude * np.clip(1.0 - r2, 0.0, None) ** exponent
        total = total + b
        better = b > best_val
        best = np.where(better, k, best)
        best_val = np.where(better, b, best_val)
    return total, best


@dataclass(frozen=True, eq=False)
class FootModel:
    """A foot's sole samples in its own frame (the same for every frame).

    ``s`` (fraction of length from the heel), ``u`` (metres across, medial
    positive), ``base`` (relative plantar pressure), ``area`` (m^2 per sample),
    ``part`` (0 heel, 1 midfoot, 2 forefoot, 3 toes), ``hull`` (indices of
    the samples on the convex hull of the sole, counter-clockwise, at most
    12), ``s_ball`` (ball site's position along the foot), the foot's
    ``length`` and ``width``, ``segment`` (0 rearfoot, 1 forefoot: behind or
    in front of ``params.midtarsal_split``) and the hulls of the two
    segments (``segment_hulls``, at most 10 vertices each).
    """

    s: np.ndarray
    u: np.ndarray
    base: np.ndarray
    area: float
    part: np.ndarray
    hull: np.ndarray
    s_ball: float
    length: float
    width: float
    segment: np.ndarray = None  # type: ignore[assignment]
    segment_hulls: tuple = ()


_PARTS = ("heel", "midfoot", "forefoot", "toes")


def foot_model(skeleton: Skeleton, spacing: float, params: PadModelParams | None = None) -> FootModel:
    """Sample the plantar shape of the skeleton's foot at ``spacing`` metres.

    Length and the ball's position come from the rest-pose distances of the
    heel, ball and toe-tip sites; width from ``skeleton.foot``.
    """
    params = params or PadModelParams()
    if skeleton.foot is None:
        raise ValidationError(f"simulate_pad: skeleton {skeleton.name!r} has no FootGeometry (skeleton.foot)")
    idx = _sole_site_indices(skeleton)
    pos, rw = forward_kinematics(skeleton, Rotation.identity(shape=(1, skeleton.n_joints)), np.zeros((1, 3)))
    st = site_positions(skeleton, pos, rw)[0][idx[0]]  # left heel, ball, toe tip
    hb = float(np.linalg.norm(st[1] - st[0]))
    bt = float(np.linalg.norm(st[2] - st[1]))
    length = hb + bt
    if not (length > 0 and hb > 0):
        raise ValidationError("simulate_pad: degenerate foot sites (heel, ball, toe tip coincide)")
    width = float(skeleton.foot.width)
    ns = max(8, int(math.ceil(length / spacing)))
    nu = max(4, int(math.ceil(width / spacing)))
    s = (np.arange(ns) + 0.5) / ns
    u = (np.arange(nu) + 0.5) / nu - 0.5
    S, U = np.meshgrid(s, u, indexing="ij")
    base, best = plantar_shape(S, U, params.plantar_regions, params.bump_exponent)
    keep = base > 0
    S, U, base, best = S[keep], U[keep], base[keep], best[keep]
    part_of = np.array([_PARTS.index(r.part) for r in params.plantar_regions])
    part = part_of[best]
    area = (length / ns) * (width / nu)
    xy = np.column_stack([U * width, S * length])
    def hull_of(idx, kmax):
        h = list(idx[ConvexHull(xy[idx]).vertices])  # counter-clockwise
        # Visvalingam-Whyatt: drop the vertex spanning the smallest triangle
        # with its neighbours until kmax remain (keeps the outline's shape)
        while len(h) > kmax:
            P = xy[h]
            a, b = np.roll(P, 1, axis=0) - P, np.roll(P, -1, axis=0) - P
            h.pop(int(np.argmin(np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]))))
        return np.asarray(h)

    allidx = np.arange(S.size)
    segment = (S >= params.midtarsal_split).astype(int)
    seg_hulls = (hull_of(allidx[segment == 0], 10), hull_of(allidx[segment == 1], 10))
    return FootModel(S, U * width, base, area, part, hull_of(allidx, 12), hb / length, length, width,
                     segment, seg_hulls)


def _sole_frames(sites: np.ndarray, ankles: np.ndarray):
    """Medial unit vectors per foot from heel, ball and ankle: ``(..., 2, 3)``.

    The foot's left-pointing normal is ``(A - H) x (B - H)`` (ankle above the
    heel-ball line), so foot roll tilts the sole; medial is -left for the left
    foot and +left for the right one. A degenerate frame falls back to the
    horizontal perpendicular of the heel-ball axis.
    """
    H, B = sites[..., 0, :], sites[..., 1, :]
    left = np.cross(ankles - H, B - H)
    n = np.linalg.norm(left, axis=-1, keepdims=True)
    axis = B - H
    fb = np.cross(np.array([0.0, 1.0, 0.0]), axis)
    fbn = np.linalg.norm(fb, axis=-1, keepdims=True)
    fb = fb / np.where(fbn > 1e-12, fbn, 1.0)
    left = np.where(n > 1e-9, left / np.where(n > 1e-12, n, 1.0), fb)
    sign = np.array([-1.0, 1.0])[:, None]  # left foot: medial = -left
    return left * sign


def _sole_weights(foot: FootModel) -> np.ndarray:
    """Interpolation weights ``(P, 3)`` of each sole sample on the heel, ball and toe-tip sites."""
    s = foot.s
    sb = foot.s_ball
    rear = s <= sb
    w = np.zeros((s.size, 3))
    t_rear = np.where(rear, s / sb, 0.0)
    t_front = np.where(rear, 0.0, (s - sb) / max(1.0 - sb, 1e-9))
    w[:, 0] = np.where(rear, 1.0 - t_rear, 0.0)
    w[:, 1] = np.where(rear, t_rear, 1.0 - t_front)
    w[:, 2] = np.where(rear, 0.0, t_front)
    return w


def sole_samples(foot: FootModel, sites: np.ndarray, ankles: np.ndarray) -> np.ndarray:
    """World positions ``(N, 2, P, 3)`` of the sole samples of both feet.

    ``sites`` ``(N, 2, 3, 3)``: per instant, side (l, r) and site (heel, ball,
    toe tip); ``ankles`` ``(N, 2, 3)``. The sole is piecewise linear along the
    foot (heel -> ball rigid with the ankle, ball -> toe tip with the toes)
    and straight across it along the medial vector of :func:`_sole_frames`.
    """
    w = _sole_weights(foot)
    med = _sole_frames(sites, ankles)  # (N, 2, 3)
    axis_pts = np.matmul(w, sites)  # (P, 3) @ (N, 2, 3, 3) -> (N, 2, P, 3)
    return axis_pts + foot.u[None, None, :, None] * med[:, :, None, :]


def _sample_speeds(foot: FootModel, site_speed_vec: np.ndarray) -> np.ndarray:
    """Speeds ``(N, 2, P)`` of the samples from the sites' velocities ``(N, 2, 3, 3)``."""
    w = _sole_weights(foot)
    v = np.matmul(w, site_speed_vec)
    return np.linalg.norm(v, axis=-1)


# ---------------------------------------------------------------------------
# Support polygon, load split, tilt
# ---------------------------------------------------------------------------

def clip_to_hull(points: np.ndarray, vertices: np.ndarray, active: np.ndarray) -> np.ndarray:
    """The nearest point of the convex hull of the active vertices, per row.

    Parameters
    ----------
    points
        ``(N, 2)`` points to clip.
    vertices
        ``(N, K, 2)`` candidate vertices (any order).
    active
        ``(N, K)`` bool: which vertices span the hull. Rows with none are
        returned unchanged.

    A point is outside the hull iff some line through it and an active vertex
    has every active vertex on one side; then the nearest point lies on the
    segment between two active vertices, found among all pairs.

    >>> sq = np.array([[[0, 0], [1, 0], [1, 1], [0, 1]]], float)
    >>> clip_to_hull(np.array([[2.0, 0.5]]), sq, np.ones((1, 4), bool))
    array([[1. , 0.5]])
    >>> clip_to_hull(np.array([[0.3, 0.4]]), sq, np.ones((1, 4), bool))
    array([[0.3, 0.4]])
    """
    p = np.asarray(points, dtype=float)
    V = np.asarray(vertices, dtype=float)
    A = np.asarray(active, dtype=bool)
    d = V - p[:, None, :]  # (N, K, 2)
    n = np.stack([-d[..., 1], d[..., 0]], axis=-1)
    cross = np.einsum("nki,nji->nkj", n, d)  # n_k . d_j
    scale = np.maximum(np.abs(cross).max(axis=(1, 2), keepdims=True), 1e-300)
    eps = 1e-9 * scale
    Aj = A[:, None, :]
    nonneg = np.all((cross >= -eps) | ~Aj, axis=-1)
    nonpos = np.all((cross <= eps) | ~Aj, axis=-1)
    outside = np.any((nonneg | nonpos) & A, axis=-1)
    a = V[:, :, None, :]
    b = V[:, None, :, :]
    ab = b - a
    L2 = np.sum(ab * ab, axis=-1)
    t = np.sum((p[:, None, None, :] - a) * ab, axis=-1) / np.where(L2 > 0, L2, 1.0)
    t = np.clip(np.where(L2 > 0, t, 0.0), 0.0, 1.0)
    q = a + t[..., None] * ab
    dist = np.sum((q - p[:, None, None, :]) ** 2, axis=-1)
    pair_ok = A[:, :, None] & A[:, None, :]
    dist = np.where(pair_ok, dist, np.inf)
    K = V.shape[1]
    flat = dist.reshape(dist.shape[0], K * K).argmin(axis=1)
    qbest = q.reshape(q.shape[0], K * K, 2)[np.arange(q.shape[0]), flat]
    has = A.any(axis=1)
    return np.where((outside & has)[:, None], qbest, p)


def load_split(cop: np.ndarray, centres: np.ndarray, strength: np.ndarray) -> np.ndarray:
    """Share of the load on each foot, ``(N, 2)`` (left, right), summing to 1.

    ``centres`` ``(N, 2, 2)`` are the feet's points of support for the lever
    arms (the simulator passes the point of each foot's support nearest to
    the COP, so a COP on the leading heel puts the load on the leading foot).
    ``lam`` is the COP's position on the segment from the right foot's point
    (0) to the left one's (1), clipped to [0, 1]; each foot's
    geometric share is weighted by its contact strength (max contact weight
    of its sole) so that a foot barely touching carries little:
    ``left = lam s_l / (lam s_l + (1 - lam) s_r)``. With one foot in
    contact it carries everything; with none, the shares are 0.

    >>> c = np.array([[[0.1, 0.0], [-0.1, 0.0]]])
    >>> load_split(np.array([[0.05, 0.02]]), c, np.array([[1.0, 1.0]])).round(3)
    array([[0.75, 0.25]])
    """
    p = np.asarray(cop, dtype=float)
    c = np.asarray(centres, dtype=float)
    s = np.asarray(strength, dtype=float)
    dv = c[:, 0] - c[:, 1]
    L2 = np.sum(dv * dv, axis=-1)
    lam = np.sum((p - c[:, 1]) * dv, axis=-1) / np.where(L2 > 1e-12, L2, 1.0)
    lam = np.where(L2 > 1e-12, np.clip(lam, 0.0, 1.0), 0.5)
    wl = lam * s[:, 0]
    wr = (1.0 - lam) * s[:, 1]
    tot = wl + wr
    # A foot with zero geometric share but the only one in contact still carries all.
    only_l = (s[:, 0] > 0) & (s[:, 1] <= 0)
    only_r = (s[:, 1] > 0) & (s[:, 0] <= 0)
    left = np.where(tot > 1e-12, wl / np.where(tot > 1e-12, tot, 1.0), 0.5)
    left = np.where(only_l, 1.0, np.where(only_r, 0.0, left))
    none = (s[:, 0] <= 0) & (s[:, 1] <= 0)
    out = np.stack([left, 1.0 - left], axis=-1)
    return np.where(none[:, None], 0.0, out)


def tilt_to_cop(weights: np.ndarray, xz: np.ndarray, target: np.ndarray, iterations: int = 12):
    """Spread a foot's load so that its centre of pressure is ``target``.

    The foot is a rigid plate on an elastic (Winkler) foundation: the sole's
    soft tissue is a bed of springs of stiffness ``w_i`` (plantar shape x
    contact), the bones press it down by a plane, so the pressure is linear in
    position where positive and zero where the plane lifts off::

        q_i = w_i max(0, a + b . (x_i - mu))      (mu: centroid of w)

    with ``(a, b)`` such that ``sum q = 1`` and the centroid of ``q`` is
    ``target``. Without lift-off the answer is one linear solve; with lift-off
    the equations are linear on each active set, so a semi-smooth Newton
    iteration (re-solve on the new active set) converges in a few steps. It
    is vectorised over rows. Unlike an exponential tilt, the linear profile
    keeps peak pressures moderate (a few times the mean) unless the COP is
    pushed to the very edge of the support. A target outside the support's
    hull is approached as far as the iterations get.

    Parameters
    ----------
    weights
        ``(M, P)`` non-negative stiffness weights.
    xz
        ``(M, P, 2)`` sample positions (m).
    target
        ``(M, 2)`` wanted centroids.

    Returns
    -------
    fractions : (M, P)
        Load fractions, summing to 1 per row (0 where the row's weights are all 0).
    centroid : (M, 2)
        The centroid reached.
    """
    w = np.asarray(weights, dtype=float)
    X = np.asarray(xz, dtype=float)
    tgt = np.asarray(target, dtype=float)
    W = w.sum(axis=1)
    ok = W > 0
    w = w / np.where(ok, W, 1.0)[:, None]
    mu = np.matmul(w[:, None, :], X)[:, 0]
    x = X[..., 0] - mu[:, 0:1]
    z = X[..., 1] - mu[:, 1:2]
    rhs = np.column_stack([np.ones(w.shape[0]), tgt - mu])  # (M, 3): sum 1, first moments

    def system(act):
        wa = np.where(act, w, 0.0)
        s0, sx, sz = wa.sum(1), (wa * x).sum(1), (wa * z).sum(1)
        sxx, szz, sxz = (wa * x * x).sum(1), (wa * z * z).sum(1), (wa * x * z).sum(1)
        A = np.stack([np.stack([s0, sx, sz], -1), np.stack([sx, sxx, sxz], -1),
                      np.stack([sz, sxz, szz], -1)], -2)
        reg = 1e-12 * (1.0 + sxx + szz)
        return A + reg[:, None, None] * np.eye(3)

    act = w > 0
    theta = np.linalg.solve(system(act), rhs[..., None])[..., 0]
    for _ in range(int(iterations)):
        lin = theta[:, 0:1] + theta[:, 1:2] * x + theta[:, 2:3] * z
        new = (lin > 0) & (w > 0)
        empty = ~new.any(axis=1)
        if not np.any(new != act):
            break
        new = np.where(empty[:, None], act, new)
        act = new
        theta = np.linalg.solve(system(act), rhs[..., None])[..., 0]
    g = w * np.clip(theta[:, 0:1] + theta[:, 1:2] * x + theta[:, 2:3] * z, 0.0, None)
    S = g.sum(axis=1, keepdims=True)
    q = np.where(S > 0, g / np.where(S > 0, S, 1.0), 0.0)
    cen = np.matmul(q[:, None, :], X)[:, 0]
    cen = np.where(ok[:, None], cen, tgt)
    q = np.where(ok[:, None], q, 0.0)
    return q, cen


# ---------------------------------------------------------------------------
# Sensor
# ---------------------------------------------------------------------------

def render_forces(xz: np.ndarray, forces: np.ndarray, frame_index: np.ndarray, n_frames: int,
                  spec: PadSpec, n_layers: int = 1, layer: np.ndarray | None = None) -> np.ndarray:
    """Area integration: add sample forces (N) into the sensels they fall in.

    Parameters
    ----------
    xz
        ``(M, 2)`` pad-world sample positions.
    forces
        ``(M,)`` force carried by each sample.
    frame_index
        ``(M,)`` output frame of each sample.
    n_layers, layer
        Optional separate layers (e.g. one per foot): ``layer`` ``(M,)`` in
        ``[0, n_layers)``.

    Returns
    -------
    ``(n_frames, n_layers, rows, cols)`` force per sensel; samples off the pad
    are dropped (a real pad does not see them).
    """
    rows, cols = spec.shape
    r, c = spec.world_to_cell(xz[:, 0], xz[:, 1])
    ri = np.floor(r + 0.5).astype(np.int64)
    ci = np.floor(c + 0.5).astype(np.int64)
    on = (ri >= 0) & (ri < rows) & (ci >= 0) & (ci < cols) & (forces != 0)
    lay = np.zeros_like(ri) if layer is None else np.asarray(layer, dtype=np.int64)
    flat = ((np.asarray(frame_index, dtype=np.int64)[on] * n_layers + lay[on]) * rows + ri[on]) * cols + ci[on]
    out = np.bincount(flat, weights=forces[on], minlength=n_frames * n_layers * rows * cols)
    return out.reshape(n_frames, n_layers, rows, cols)


def _sensor_pattern(spec: PadSpec, params: PadModelParams, rng: np.random.Generator):
    """The pad's fixed per-sensel gain and dead-sensel mask (drawn once per recording)."""
    shape = spec.shape
    gain = np.ones(shape)
    if params.gain_sd > 0:
        gain = np.clip(rng.normal(1.0, params.gain_sd, size=shape), 0.0, None)
    dead = np.zeros(shape, dtype=bool)
    if params.dead_fraction > 0:
        dead = rng.random(shape) < params.dead_fraction
    return gain, dead


def _readout(kpa, spec, params, gain, dead, rng):
    """Gain, noise, dead sensels and calibration (see :func:`sensor_readout`).

    When the additive noise cannot reach the contact threshold (threshold >
    7 sd: probability < 1e-12 per sensel), unloaded sensels stay 0 and the
    noise is drawn for the loaded sensels only, which is much faster.
    """
    y = kpa * gain
    sparse = params.noise_add_kpa * 7.0 < spec.threshold_kpa
    if sparse:
        on = np.nonzero(y > 0)
        v = y[on]
        if params.noise_mult_sd > 0:
            v = v * (1.0 + params.noise_mult_sd * rng.standard_normal(v.shape))
        if params.noise_add_kpa > 0:
            v = v + params.noise_add_kpa * rng.standard_normal(v.shape)
        y = np.zeros_like(y)
        y[on] = v
    else:
        if params.noise_mult_sd > 0:
            y = y * (1.0 + params.noise_mult_sd * rng.standard_normal(kpa.shape))
        if params.noise_add_kpa > 0:
            y = y + params.noise_add_kpa * rng.standard_normal(kpa.shape)
    y = np.where(dead, 0.0, np.maximum(y, 0.0))
    return spec.to_levels(y)


def sensor_readout(kpa: np.ndarray, spec: PadSpec, params: PadModelParams | None = None,
                   rng: np.random.Generator | None = None) -> np.ndarray:
    """Pressure (kPa) ``(T, rows, cols)`` -> the pad's ``uint8`` levels.

    ``measured = kpa * gain * (1 + N(0, noise_mult_sd)) + N(0, noise_add_kpa)``
    with a fixed per-sensel ``gain ~ N(1, gain_sd)`` (clipped at 0), dead
    sensels (``dead_fraction``) read 0, then ``spec.to_levels`` (0 below the
    threshold, ``ceil`` to a level, saturating at the top level).
    """
    params = params or PadModelParams()
    rng = _as_rng(rng)
    x = np.asarray(kpa, dtype=float)
    if x.shape[1:] != spec.shape:
        raise ValidationError(f"sensor_readout: frames must be (T, {spec.rows}, {spec.cols}), got {x.shape}")
    gain, dead = _sensor_pattern(spec, params, rng)
    return _readout(x, spec, params, gain, dead, rng)


# ---------------------------------------------------------------------------
# The simulator
# ---------------------------------------------------------------------------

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


def _shrink_dynamic(d, centres, w, xz, params):
    """Each foot's share of the pendulum's dynamic COP term, weighed by reliability.

    The dynamic term ``d = p - x_c`` ``(N, 2)`` has an error ``e = e0 + k |d|``
    (``params.cop_error_static``, ``params.cop_error_dynamic``); the foot's
    support spreads the COP with covariance ``S`` (of the contact-weighted
    plantar shape). The Gaussian posterior keeps ``S (S + e^2 I)^-1 d``: in
    quiet standing (|d| of mm) nearly all of it along the foot; in fast
    dynamics (walking, |d| of decimetres from mocap) little, and least across
    the narrow foot. Returns ``(N, 2, 2)``, per foot.
    """
    W = w.sum(axis=-1)
    Ws = np.where(W > 0, W, 1.0)
    dx = xz[..., 0] - centres[..., 0:1]
    dz = xz[..., 1] - centres[..., 1:2]
    sxx = (w * dx * dx).sum(-1) / Ws
    szz = (w * dz * dz).sum(-1) / Ws
    sxz = (w * dx * dz).sum(-1) / Ws
    e2 = ((params.cop_error_static + params.cop_error_dynamic * np.linalg.norm(d, axis=-1)) ** 2)[:, None]
    a, b, c = sxx + e2, sxz, szz + e2
    det = np.where(a * c - b * b > 1e-30, a * c - b * b, 1e-30)
    rx = np.broadcast_to(d[:, None, 0], sxx.shape)
    rz = np.broadcast_to(d[:, None, 1], sxx.shape)
    yx = (c * rx - b * rz) / det
    yz = (a * rz - b * rx) / det
    out = np.stack([sxx * yx + sxz * yz, sxz * yx + szz * yz], axis=-1)
    return np.where((W > 0)[..., None], out, d[:, None, :])


def _spread_two_segments(foot: FootModel, params: PadModelParams, w, c, xz, target):
    """Each foot's load over its sole: a rearfoot and a forefoot plate (see :func:`simulate_pad`).

    The foot bends at the midtarsal joints, so its two segments (heel and
    midfoot; metatarsal heads and toes) share the load by the lever rule --
    the foot's COP between the segments' contact centroids (weighted by their
    contact strength, like the two feet) -- and each spreads its share over
    its own elastic bed (:func:`tilt_to_cop`) towards its share of the COP
    (its centroid shifted by the COP's offset, clipped to its shrunk hull).

    Returns load fractions ``(N, 2, P)`` (summing to 1 per loaded foot) and
    the COP reached ``(N, 2, 2)``.
    """
    N = w.shape[0]
    seg = foot.segment
    idx = [np.flatnonzero(seg == k) for k in (0, 1)]
    wk = [w[..., i] for i in idx]
    xk = [xz[:, :, i] for i in idx]
    Ws = np.stack([a.sum(axis=-1) for a in wk], axis=-1)  # (N, 2, 2seg)
    cs = np.stack([np.matmul(a[:, :, None, :], x)[:, :, 0] for a, x in zip(wk, xk)], axis=2)
    cs = cs / np.where(Ws > 0, Ws, 1.0)[..., None]
    cs = np.where((Ws > 0)[..., None], cs, xz.mean(axis=2)[:, :, None, :])
    strength = np.stack([c[..., i].max(-1) for i in idx], axis=-1)
    # lever rule between the segments: index 0 of load_split is "left" -> forefoot
    sh = load_split(target.reshape(N * 2, 2), cs[:, :, ::-1].reshape(N * 2, 2, 2),
                    strength[..., ::-1].reshape(N * 2, 2)).reshape(N, 2, 2)[..., ::-1]  # (rear, front)
    q = np.einsum("nfk,nfki->nfi", sh, cs)
    tseg = cs + (target - q)[:, :, None, :]
    fracs, cens = [], []
    for k, hv in enumerate(foot.segment_hulls):
        hverts = xz[:, :, hv]
        dv = hverts - cs[:, :, k, None, :]
        dn = np.linalg.norm(dv, axis=-1, keepdims=True)
        hverts = cs[:, :, k, None, :] + dv * np.clip(1.0 - params.support_margin / np.where(dn > 0, dn, 1.0),
                                                      0.0, None)
        hact = c[:, :, hv] >= params.support_contact
        if k == 1:  # toes only when the metatarsal heads are up (see the support polygon)
            toe_v = foot.part[hv] == 3
            hact = hact & ~(toe_v & (hact & ~toe_v).any(axis=-1, keepdims=True))
        K = hv.size
        tk = clip_to_hull(tseg[:, :, k].reshape(N * 2, 2), hverts.reshape(N * 2, K, 2), hact.reshape(N * 2, K))
        fk, ck = tilt_to_cop(wk[k].reshape(N * 2, -1), xk[k].reshape(N * 2, -1, 2), tk, params.tilt_iterations)
        fracs.append(fk.reshape(N, 2, -1))
        cens.append(ck.reshape(N, 2, 2))
    frac = np.empty_like(w)
    frac[..., idx[0]] = sh[..., 0:1] * fracs[0]
    frac[..., idx[1]] = sh[..., 1:2] * fracs[1]
    cen = sh[..., 0:1] * cens[0] + sh[..., 1:2] * cens[1]
    # a foot with no load anywhere keeps its target as its (unused) COP
    tot = sh.sum(axis=-1, keepdims=True)
    cen = np.where(tot > 0, cen / np.where(tot > 0, tot, 1.0), target)
    return frac, cen


def _as_rng(rng) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(0 if rng is None else rng)


def _interp(a: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``a`` (T, ...) at fractional frame indices ``u``."""
    T = a.shape[0]
    u = np.clip(u, 0.0, T - 1)
    i0 = np.minimum(np.floor(u).astype(int), max(T - 2, 0))
    i1 = np.minimum(i0 + 1, T - 1)
    w = (u - i0).reshape((-1,) + (1,) * (a.ndim - 1))
    return (1.0 - w) * a[i0] + w * a[i1]


def foot_tracks(motion: Motion, placement: PadPlacement | None = None, spec: PadSpec = PAPER_PAD,
                params: PadModelParams | None = None):
    """Pad-world joints, sole sites ``(T, 2, 3, 3)`` and ankles ``(T, 2, 3)`` of a motion.

    Returns ``(positions, sole_sites, ankles, placement)``.
    """
    params = params or PadModelParams()
    sk = motion.skeleton
    pos, rw = motion.fk()
    sites = site_positions(sk, pos, rw)
    if placement is None:
        placement = estimate_placement(motion, spec, params, pos, sites)
    idx = _sole_site_indices(sk)
    P = placement.apply(pos)
    S = placement.apply(sites[:, idx.ravel()]).reshape(motion.n_frames, 2, 3, 3)
    A = P[:, [sk.role("ankle", "left"), sk.role("ankle", "right")]]
    return P, S, A, placement


def simulate_pad(motion: Motion, spec: PadSpec = PAPER_PAD, params: PadModelParams | None = None,
                 rng=None, placement: PadPlacement | None = None) -> PadSimulation:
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

    Returns
    -------
    PadSimulation
    """
    params = params or PadModelParams()
    if not isinstance(motion, Motion):
        raise ValidationError(f"simulate_pad: expected a Motion, got {type(motion).__name__}")
    ratio = motion.rate / spec.rate
    r = int(round(ratio))
    if r < 1 or abs(ratio - r) > 1e-6:
        n = max(1, int(math.ceil(ratio - 1e-9)))
        new_rate = n * spec.rate
        warnings.warn(
            f"simulate_pad: motion rate {motion.rate:g} Hz is not a multiple of the pad rate "
            f"{spec.rate:g} Hz; resampling the motion to {new_rate:g} Hz ({n} frames per pad frame)",
            UserWarning, stacklevel=2)
        motion = motion.resample(new_rate)
        r = n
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
    gen = _as_rng(rng)
    gain, dead = _sensor_pattern(spec, params, gen)
    n_sub = int(params.subframes)
    parts = []
    for p0 in range(0, n_pad, _CHUNK):
        p1 = min(n_pad, p0 + _CHUNK)
        k = np.arange(n_sub)
        u = (np.arange(p0, p1)[:, None] * r + (k[None, :] + 0.5) * r / n_sub - 0.5).ravel()
        parts.append(_render_chunk(foot, spec, params, u, p1 - p0, n_sub, S, A, site_vel, force, cop_pend,
                                   com_f, gain, dead, gen))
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


#: Pad frames rendered at once (bounds memory: ~P x 2 x 3 floats per instant).
_CHUNK = 256


def _render_chunk(foot, spec, params, u, n_pad, n_sub, S, A, site_vel, force, cop_pend, com_f, gain, dead, gen):
    """Contact, load and sensor for the instants ``u`` (motion-frame units) of ``n_pad`` pad frames."""
    N = u.size
    Si = _interp(S, u)
    Ai = _interp(A, u)
    Vi = _interp(site_vel, u)
    Fi = _interp(force, u)
    Pi = _interp(cop_pend, u)

    # -- sole samples and contact ------------------------------------------------
    X = sole_samples(foot, Si, Ai)  # (N, 2, P, 3)
    spd = _sample_speeds(foot, Vi)  # (N, 2, P)
    c = contact_weight(X[..., 1], spd, params)  # (N, 2, P)
    w = foot.base[None, None, :] * c
    xz = X[..., [0, 2]]
    strength = c.max(axis=-1)  # (N, 2)
    Fi = Fi * strength.max(axis=-1)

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
    p_clip = clip_to_hull(Pi, hverts.reshape(N, 2 * K, 2), hact.reshape(N, 2 * K))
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
    # foot's support spread (_shrink_dynamic); the quasi-static part is kept.
    Ci = _interp(com_f[:, [0, 2]], u)
    d_i = p_clip - Ci
    targets = centres + (Ci - q)[:, None, :] + _shrink_dynamic(d_i, centres, w, xz, params)
    ft = clip_to_hull(targets.reshape(N * 2, 2), hverts.reshape(N * 2, K, 2),
                      hact.reshape(N * 2, K)).reshape(N, 2, 2)
    frac, cen = _spread_two_segments(foot, params, w, c, xz, ft)
    foot_force = Fi[:, None] * share  # (N, 2)
    sample_force = foot_force[..., None] * frac  # (N, 2, P)

    # -- render, average subframes, sensor ------------------------------------------
    Pn = foot.s.size
    fidx = np.broadcast_to((np.arange(N) // n_sub)[:, None, None], (N, 2, Pn)).ravel()
    layer = np.broadcast_to(np.array([0, 1])[None, :, None], (N, 2, Pn)).ravel()
    grid = render_forces(xz.reshape(-1, 2), sample_force.ravel(), fidx, n_pad, spec, 2, layer) / n_sub
    kpa = grid / spec.sensel_area / 1000.0  # (n_pad, 2, rows, cols)
    total_kpa = kpa.sum(axis=1)
    levels = _readout(total_kpa, spec, params, gain, dead, gen)
    labels = np.where(kpa[:, 0] >= kpa[:, 1], 1, 2)
    labels = np.where((levels > 0) & (total_kpa > 0), labels, 0).astype(np.int8)

    # -- ground truth per pad frame ------------------------------------------------------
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

    def region_contact(part):
        bw = foot.base * (foot.part == part)
        return (c @ bw) / bw.sum()

    return {
        "levels": levels,
        "labels": labels,
        "total_force": per_pad(Fi),
        "force_on_pad": grid.sum(axis=(1, 2, 3)),
        "cop": cop,
        "load_share": sh,
        "heel_contact": per_pad(region_contact(0)) >= params.flag_fraction,
        "forefoot_contact": per_pad(region_contact(2)) >= params.flag_fraction,
        "ankle_xz": per_pad(Ai[..., [0, 2]]),
        "com": per_pad(_interp(com_f, u)),
    }
