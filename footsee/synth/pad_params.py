"""The pad simulator's parameters, each with its unit and source (:func:`parameter_table`).

:class:`PadModelParams` holds every parameter of :func:`footsee.synth.pad_model.simulate_pad`:
body (mass, gravity), COM filtering, placement, contact, the plantar shape
(:data:`DEFAULT_PLANTAR_REGIONS`), load spread, sampling and the sensor's noise.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

from ..errors import ValidationError

__all__ = ["PlantarRegion", "DEFAULT_PLANTAR_REGIONS", "PadModelParams", "parameter_table"]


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
        0.1, "kPa", "additive noise (assumption), at most a seventh of the pad's 1 kPa contact threshold "
        "so that unloaded sensels stay 0, the threshold's purpose (0.3 kPa, above a seventh, drew about "
        "2 level-1 sensels per frame anywhere on the pad)")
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
