"""Virtual performers: body, style and pad parameters sampled from stated ranges.

Beyond the paper. FootSee's database is one performer (§4.1, §7); a user of
the workbench is someone else. The pad is simulated from motion
(:mod:`footsee.synth.pad_model`), so a database can be re-simulated as other
people would produce it (:mod:`footsee.synth.resimulate`) and a recognizer
trained on the database plus such *virtual performers*
(:func:`footsee.synth.augment.augment`). This module is the sampler:
:func:`sample_performers` draws :class:`VirtualPerformer` s from the ranges of
:data:`PERFORMER_RANGES`, each stated up front with its unit and source
(:func:`parameter_table` lists them like the pad simulator's own table).

Three groups of parameters:

* **body** -- stature (a scale of the database performer's 1.75 m, or of a
  real take's own actor), body mass (through the body-mass index; it reaches
  the simulator as :attr:`~footsee.synth.pad_model.PadModelParams.body_mass`),
  foot length and width (relative to the stature-proportional foot of
  :func:`footsee.skeleton.common_skeleton`, 0.152 H and 0.055 H);
* **movement** -- tempo (every phase duration times it), extent and the style
  fields of :class:`~footsee.synth.subject.Subject` (stance width and toe-out,
  knee and trunk, arm carriage and swing, guard, sway, holds, kick chamber,
  asymmetry, dominant side, lateral bias, variability), and mirroring (the
  whole take reflected left-right, the sides of its labels swapped);
* **pad** -- where the performer stands (+-5 cm, +-10 deg) and the
  simulator's plantar shape (:data:`footsee.calibration.PARAMETERS`, a
  sub-box of their prior that keeps the footprint statistics inside the
  real feet's spread: ``tests/test_performers.py`` checks its corners) and
  sensor noise.

Real takes (HDM05) keep their own movement: for them only the body, tempo,
mirroring and pad parameters apply (:mod:`footsee.synth.resimulate`).

**Excluded performers.** No virtual performer takes the default benchmark
performer's own values (:data:`~footsee.synth.subject.TEST_SUBJECT`, who is
also the enrolment user of the default data): for every movement and body
parameter, the values within ``exclusion`` (default 10 %) of the range's
width of that performer's value are cut out of the range, so each sampled
value lies at least that far from it (:func:`excluded_intervals`,
:func:`in_neighbourhood`). The comparison is made on the parameters *as the
pad sees them*: a mirrored performer's lateral bias and dominant side are
reflected first. The dominant side (a category) and the pad parameters (the
recording set-up, the same for every performer of the default data) are not
excluded.

**Stratified.** Performers are drawn in blocks of :data:`BLOCK` (8) as a
Latin hypercube: within a block, each parameter's range (holes removed) is
cut into 8 equal strata and every performer takes another one, so even a
few performers span every range (independent draws leave gaps: of 8 tempos
drawn independently, 7 fell below 1.06 for seed 0). A yes/no parameter
follows its probability within a block (4 of 8 mirrored).

Everything is reproducible from the seed: performer ``k`` of
``sample_performers(n, seed)`` does not depend on ``n``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..errors import ValidationError
from .anthropometry import REFERENCE_BMI, body_mass_from_height
from .pad_model import PadModelParams
from .subject import DATABASE_SUBJECT, TEST_SUBJECT, Subject

__all__ = [
    "ParameterRange",
    "PERFORMER_RANGES",
    "REFERENCE_HEIGHT",
    "FOOT_LENGTH_FRACTION",
    "FOOT_WIDTH_FRACTION",
    "DEFAULT_EXCLUSION",
    "BLOCK",
    "VirtualPerformer",
    "parameter_table",
    "performer_values",
    "excluded_intervals",
    "in_neighbourhood",
    "sample_performer",
    "sample_performers",
]

#: Stature the procedural stature scale multiplies: the database performer's.
REFERENCE_HEIGHT = DATABASE_SUBJECT.height
#: Foot length and width over stature in :func:`footsee.skeleton.common_skeleton` (Winter 2009, Fig. 4.1).
FOOT_LENGTH_FRACTION = 0.152
FOOT_WIDTH_FRACTION = 0.055
#: Half-width of the hole cut around an excluded performer's value, as a fraction of the range.
DEFAULT_EXCLUSION = 0.10
#: Performers per Latin-hypercube block (module docstring).
BLOCK = 8

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class ParameterRange:
    """One sampled parameter: uniform on ``[low, high]`` (``unit``, ``source``).

    ``group`` is ``"body"``, ``"movement"`` or ``"pad"``; ``applies`` says
    which databases it changes: ``"all"`` or ``"procedural"`` (style fields
    that only a re-generated procedural take can follow); ``excluded``:
    whether an excluded performer's value is cut out of the range.
    ``display`` converts a value for the table (degrees for angles).
    ``probability``: a yes/no parameter (0 or 1, 1 with this probability)
    instead of a uniform one; its range is then ``[0, 1]``.
    """

    name: str
    low: float
    high: float
    unit: str
    source: str
    group: str = "movement"
    applies: str = "all"
    excluded: bool = True
    display: float = 1.0
    probability: float | None = None

    def __post_init__(self) -> None:
        if not (self.low < self.high):
            raise ValidationError(f"ParameterRange {self.name}: need low < high, got [{self.low}, {self.high}]")
        if self.group not in ("body", "movement", "pad") or self.applies not in ("all", "procedural"):
            raise ValidationError(f"ParameterRange {self.name}: bad group {self.group!r} or applies {self.applies!r}")
        if self.probability is not None and not (0.0 <= self.probability <= 1.0 and (self.low, self.high) == (0, 1)):
            raise ValidationError(f"ParameterRange {self.name}: a yes/no parameter needs [0, 1] and a probability")

    @property
    def width(self) -> float:
        return self.high - self.low


def _r(name, low, high, unit, source, group="movement", applies="procedural", excluded=True, display=1.0,
       probability=None):
    return ParameterRange(name, float(low), float(high), unit, source, group, applies, excluded, display,
                          probability)


_PRIETO = "Prieto et al. 1996, IEEE TBME 43(9): healthy young adults' COP sway, a few mm RMS, AP > ML, below 1 Hz"
_ASSUME = "assumption: around the database performer's value, inside Subject's plausibility range"

#: The sampled parameters, their ranges and sources (:func:`parameter_table`).
PERFORMER_RANGES: tuple[ParameterRange, ...] = (
    # -- body ------------------------------------------------------------------------------------
    _r("stature_scale", 0.88, 1.12, "x",
       "+-12 % of 1.75 m (procedural) or of a real take's actor: 1.54-1.96 m spans adult statures from "
       "about the 5th percentile of women to beyond the 95th of men (Gordon et al. 2014, ANSUR II: women "
       "5th ~1.52 m, men 95th ~1.87 m)", "body", "all"),
    _r("bmi_scale", 0.75, 1.25, "x",
       f"body mass = BMI x stature^2, BMI {REFERENCE_BMI:.1f} kg/m^2 times this: 17.1-28.6 kg/m^2, the WHO "
       "classes underweight to overweight; +-25 % of the mass at a given stature", "body", "all"),
    _r("foot_length_ratio", 0.94, 1.06, "x",
       "foot length over 0.152 x stature (Winter 2009 Fig. 4.1: the foot is ~15 % of stature); the ratio "
       "varies ~3 % (1 SD) between adults (ANSUR II foot length SD ~4.5 %, correlation with stature ~0.7): "
       "+-2 SD", "body", "all"),
    _r("foot_width_ratio", 0.90, 1.10, "x",
       "foot width over 0.055 x stature (Winter 2009 Fig. 4.1); breadth over length varies ~5 % (1 SD) "
       "between adults (ANSUR II): +-2 SD", "body", "all"),
    # -- movement --------------------------------------------------------------------------------
    _r("tempo", 0.7, 1.4, "x",
       "every phase duration times this (the issue's 0.7-1.4 x; self-paced movement varies about +-20 % "
       "between adults, e.g. walking cadence ~95-135 steps/min, Perry & Burnfield 2010)", "movement", "all"),
    _r("amplitude", 0.8, 1.2, "x", "extents of kicks, steps, shifts and squats; " + _ASSUME),
    _r("stance_width", 0.13, 0.26, "m",
       "heel-centre distance in quiet stance: McIlroy & Maki 1997, Clin Biomech 12(1): ~0.17 m preferred, "
       "narrower and wider stances common; kept >= foot width + 3 cm"),
    _r("toe_out", 3 * _DEG, 16 * _DEG, "deg",
       "per foot; McIlroy & Maki 1997: ~14 deg between the feet's long axes (7 deg each)", display=1 / _DEG),
    _r("knee_flexion", 3 * _DEG, 14 * _DEG, "deg", "soft knees in quiet stance; " + _ASSUME, display=1 / _DEG),
    _r("trunk_lean", -2 * _DEG, 8 * _DEG, "deg", "forward lean in quiet stance; " + _ASSUME, display=1 / _DEG),
    _r("arm_abduction", 3 * _DEG, 18 * _DEG, "deg", "arm carriage; " + _ASSUME, display=1 / _DEG),
    _r("elbow_flexion", 5 * _DEG, 45 * _DEG, "deg", "arm carriage; " + _ASSUME, display=1 / _DEG),
    _r("arm_swing", 0.6, 1.6, "x", "balancing and swinging arm movements; " + _ASSUME),
    _r("guard_height", 0.7, 1.3, "x", "fists' height in the guard; " + _ASSUME),
    _r("sway_ap", 0.003, 0.009, "m", "COM sway RMS, antero-posterior; " + _PRIETO),
    _r("sway_ml", 0.002, 0.005, "m", "COM sway RMS, medio-lateral; " + _PRIETO),
    _r("sway_frequency", 0.2, 0.6, "Hz", "corner frequency of the sway noise; " + _PRIETO),
    _r("hold_scale", 0.6, 1.8, "x", "how long shifted poses are held; " + _ASSUME),
    _r("kick_chamber", 0.6, 1.4, "x", "knee chamber before a kick's extension; " + _ASSUME),
    _r("asymmetry", 0.0, 0.2, "-", "the non-dominant side's extents are 1 - this of the dominant's; " + _ASSUME),
    _r("lateral_bias", -0.01, 0.01, "m", "neutral COM offset towards the left foot (as seen on the pad); "
       + _ASSUME),
    _r("variability", 0.05, 0.14, "-", "relative SD of per-repetition durations and extents; " + _ASSUME),
    _r("left_dominant", 0.0, 1.0, "yes/no",
       "probability of a left-dominant performer (as seen on the pad): ~10.6 % are left-handed "
       "(Papadatou-Pastou et al. 2020, Psychol Bull 146:481), footedness similar; a category, not excluded",
       excluded=False, probability=0.12),
    _r("mirrored", 0.0, 1.0, "yes/no",
       "probability that the take is re-simulated mirrored (labels' sides swapped): the data gets both "
       "sides of every sided action; not excluded", applies="all", excluded=False,
       probability=0.5),
    # -- pad ---------------------------------------------------------------------------------------
    _r("pad_dx", -0.05, 0.05, "m", "where the performer stands on the pad, left-right (the issue's +-5 cm)",
       "pad", "all", False),
    _r("pad_dz", -0.05, 0.05, "m", "where the performer stands on the pad, front-back (+-5 cm)", "pad", "all", False),
    _r("pad_yaw", -10 * _DEG, 10 * _DEG, "deg", "the performer's facing on the pad (the issue's +-10 deg)",
       "pad", "all", False, 1 / _DEG),
    _r("heel_scale", 0.90, 1.10, "x",
       "calibration.PARAMETERS heel_scale (prior 0.6-1.4); this sub-box keeps the calibration's footprint "
       "statistics within 2 SD of the real feet's (figures/calibration_stats.json; corners 1.9 SD at most, tested)", "pad", "all", False),
    _r("forefoot_scale", 0.90, 1.10, "x", "calibration.PARAMETERS forefoot_scale (prior 0.6-1.4); as above",
       "pad", "all", False),
    _r("midfoot_amplitude", 0.15, 0.32, "-", "calibration.PARAMETERS midfoot_amplitude (prior 0.02-0.7, "
       "default 0.25); as above", "pad", "all", False),
    _r("midfoot_half_width", 0.17, 0.25, "-", "calibration.PARAMETERS midfoot_half_width (prior 0.08-0.40, "
       "default 0.21); as above", "pad", "all", False),
    _r("gain_sd", 0.03, 0.10, "-", "fixed-pattern gain spread per sensel (XSensor quotes +-5-10 % accuracy)",
       "pad", "all", False),
    _r("noise_mult_sd", 0.01, 0.05, "-", "frame-to-frame multiplicative noise (simulator default 0.03)",
       "pad", "all", False),
    _r("noise_add_kpa", 0.1, 0.3, "kPa",
       "additive noise; up to the simulator's default 0.3 kPa, which leaves an unloaded sensel at 0 in all but "
       "~4 of 10,000 readings at the paper pad's 1 kPa threshold (at 0.6 kPa ~5 % of the empty pad lights up)",
       "pad", "all", False),
)

_BY_NAME = {r.name: r for r in PERFORMER_RANGES}
_SUBJECT_FIELDS = ("tempo", "amplitude", "stance_width", "toe_out", "knee_flexion", "trunk_lean", "arm_abduction",
                   "elbow_flexion", "arm_swing", "guard_height", "sway_ap", "sway_ml", "sway_frequency",
                   "hold_scale", "kick_chamber", "asymmetry", "lateral_bias", "variability")
_PLANTAR = ("heel_scale", "forefoot_scale", "midfoot_amplitude", "midfoot_half_width")


def parameter_table(ranges: Sequence[ParameterRange] = PERFORMER_RANGES) -> list[dict]:
    """Rows ``{name, unit, low, high, probability, group, applies, excluded, source}`` (angles in degrees).

    >>> rows = parameter_table()
    >>> [r for r in rows if r["name"] == "tempo"][0]["low"]
    0.7
    """
    return [{"name": r.name, "unit": r.unit, "low": round(r.low * r.display, 6), "high": round(r.high * r.display, 6),
             "probability": r.probability, "group": r.group, "applies": r.applies, "excluded": r.excluded, "source": r.source} for r in ranges]


@dataclass(frozen=True)
class VirtualPerformer:
    """One sampled performer.

    ``values`` holds every sampled parameter of :data:`PERFORMER_RANGES` as
    the pad sees it (sorted ``(name, value)`` pairs, radians for angles;
    ``mirrored`` and ``left_dominant`` are 0 or 1). ``subject`` is the
    procedural performer that produces it (for a mirrored performer, the
    unmirrored one: its lateral bias and dominant side are reflected back,
    since the whole take is mirrored after it is generated). ``pad_params``
    carries the body mass, the plantar shape and the noise to the simulator.
    ``seed`` seeds the movements, ``pad_seed`` the sensor noise.
    """

    name: str
    index: int
    seed: int
    pad_seed: int
    values: tuple
    subject: Subject
    pad_params: PadModelParams = field(repr=False)

    def value(self, name: str) -> float:
        """A sampled value by name (:data:`PERFORMER_RANGES`)."""
        try:
            return dict(self.values)[name]
        except KeyError:
            raise KeyError(f"virtual performer has no parameter {name!r}") from None

    @property
    def mirrored(self) -> bool:
        return bool(self.value("mirrored"))

    @property
    def tempo(self) -> float:
        return self.value("tempo")

    @property
    def stature_scale(self) -> float:
        return self.value("stature_scale")

    @property
    def placement_offset(self) -> tuple[float, float, float]:
        """``(dx, dz, yaw)``: metres and radians added to where the simulator would place the take."""
        return self.value("pad_dx"), self.value("pad_dz"), self.value("pad_yaw")

    def to_dict(self) -> dict:
        """JSON-ready: name, seeds and the sampled values."""
        return {"name": self.name, "index": self.index, "seed": self.seed, "pad_seed": self.pad_seed,
                "values": {k: float(v) for k, v in self.values}}


def performer_values(subject: Subject, mirrored: bool = False) -> dict[str, float]:
    """A procedural performer's parameters in :data:`PERFORMER_RANGES`' terms, as the pad sees them.

    Stature relative to :data:`REFERENCE_HEIGHT`, mass as a BMI scale, foot
    ratios 1 (the common skeleton's proportional feet), lateral bias and
    dominant side reflected when ``mirrored``.

    >>> v = performer_values(TEST_SUBJECT)
    >>> round(v["stature_scale"], 3), v["tempo"], v["left_dominant"]
    (0.914, 1.2, 1.0)
    """
    out = {"stature_scale": subject.height / REFERENCE_HEIGHT,
           "bmi_scale": subject.mass / body_mass_from_height(subject.height),
           "foot_length_ratio": 1.0, "foot_width_ratio": 1.0}
    for f in _SUBJECT_FIELDS:
        out[f] = float(getattr(subject, f))
    left = subject.dominant == "left"
    if mirrored:
        out["lateral_bias"] = -out["lateral_bias"]
        left = not left
    out["left_dominant"] = 1.0 if left else 0.0
    out["mirrored"] = 1.0 if mirrored else 0.0
    return out


def excluded_intervals(rng_: ParameterRange, excluded: Sequence[Subject], exclusion: float = DEFAULT_EXCLUSION
                       ) -> list[tuple[float, float]]:
    """The holes ``(a, b)`` cut out of one range around the excluded performers' values.

    >>> r = ParameterRange("tempo", 0.7, 1.4, "x", "")
    >>> [(round(a, 3), round(b, 3)) for a, b in excluded_intervals(r, [TEST_SUBJECT])]
    [(1.13, 1.27)]
    """
    if not rng_.excluded or exclusion <= 0:
        return []
    half = exclusion * rng_.width
    holes = []
    for s in excluded:
        v = performer_values(s)[rng_.name]
        holes.append((v - half, v + half))
    return sorted(holes)


def in_neighbourhood(performer: VirtualPerformer, subject: Subject, exclusion: float = DEFAULT_EXCLUSION,
                     ranges: Sequence[ParameterRange] = PERFORMER_RANGES) -> list[str]:
    """The excluded parameters in which ``performer`` lies within the hole around ``subject``'s value.

    Empty for every performer that :func:`sample_performers` draws with
    ``subject`` among its excluded performers.
    """
    ref = performer_values(subject)
    hits = []
    for r in ranges:
        if r.excluded and abs(performer.value(r.name) - ref[r.name]) < exclusion * r.width:
            hits.append(r.name)
    return hits


def _uniform_outside(u: float, r: ParameterRange, holes: list[tuple[float, float]]) -> float:
    """The quantile ``u`` in [0, 1) of the uniform distribution on ``[low, high]`` minus the (open) holes."""
    pieces, lo = [], r.low
    for a, b in holes:
        if a > lo:
            pieces.append((lo, min(a, r.high)))
        lo = max(lo, b)
    if lo < r.high:
        pieces.append((lo, r.high))
    pieces = [(a, b) for a, b in pieces if b > a]
    if not pieces:
        raise ValidationError(f"sample_performers: the exclusions leave nothing of {r.name}'s range")
    lengths = np.array([b - a for a, b in pieces])
    u = float(u) * float(lengths.sum())
    for (a, b), n in zip(pieces, lengths):
        if u <= n:
            return a + u
        u -= n
    return pieces[-1][1]


def _draw(u: float, r: ParameterRange, excluded, exclusion) -> float:
    """The value at quantile ``u`` of a parameter's distribution (holes removed; yes/no: ``u < p``)."""
    if r.probability is not None:
        return 1.0 if u < r.probability else 0.0
    return _uniform_outside(u, r, excluded_intervals(r, excluded, exclusion))


def _block_quantiles(seed: int, block: int, position: int, n_params: int) -> np.ndarray:
    """Latin-hypercube quantiles of one performer: parameter ``j`` in stratum ``perm_j[position]`` of :data:`BLOCK`."""
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, int(block), 0xB10C])
    perms = np.stack([rng.permutation(BLOCK) for _ in range(n_params)])
    jitter = rng.uniform(size=(n_params, BLOCK))
    return (perms[:, position] + jitter[:, position]) / BLOCK


def _pad_params(values: dict, mass: float, base: PadModelParams | None) -> PadModelParams:
    from ..calibration import plantar_regions_for  # the plantar parameters' one definition

    base = base or PadModelParams()
    regions = plantar_regions_for([values[k] for k in _PLANTAR], base.plantar_regions)
    return base.with_(body_mass=float(mass), plantar_regions=regions, gain_sd=values["gain_sd"],
                      noise_mult_sd=values["noise_mult_sd"], noise_add_kpa=values["noise_add_kpa"])


def sample_performer(index: int, seed: int = 0, ranges: Sequence[ParameterRange] = PERFORMER_RANGES,
                     exclude: Sequence[Subject] = (TEST_SUBJECT,), exclusion: float = DEFAULT_EXCLUSION,
                     pad_params: PadModelParams | None = None) -> VirtualPerformer:
    """Performer ``index`` of the stream seeded by ``seed`` (independent of how many are drawn).

    Parameters
    ----------
    index, seed
        Which performer and which stream: the generator is seeded by both.
    ranges
        The parameter ranges (default :data:`PERFORMER_RANGES`); each must
        name a parameter of the default table.
    exclude
        Performers whose values are cut out of every excluded range (module
        docstring); default the default benchmark's :data:`TEST_SUBJECT`.
    exclusion
        Half-width of each hole as a fraction of the range's width.
    pad_params
        The simulator parameters the sampled ones replace (default
        :class:`PadModelParams`).
    """
    names = {r.name for r in ranges}
    if names != set(_BY_NAME):
        missing = sorted(set(_BY_NAME) - names) + sorted(names - set(_BY_NAME))
        raise ValidationError(f"sample_performers: ranges must cover exactly the default parameters; differs in {missing}")
    if not (0.0 <= exclusion < 0.5):
        raise ValidationError(f"sample_performers: exclusion must be in [0, 0.5), got {exclusion!r}")
    rng = np.random.default_rng([int(seed) & 0xFFFFFFFF, int(index), 0x5EED])
    u = _block_quantiles(seed, int(index) // BLOCK, int(index) % BLOCK, len(ranges))
    values: dict[str, float] = {}
    by = {r.name: r for r in ranges}
    for r, q in zip(ranges, u):
        values[r.name] = _draw(q, r, exclude, exclusion)
    height = REFERENCE_HEIGHT * values["stature_scale"]
    foot_w = FOOT_WIDTH_FRACTION * height * values["foot_width_ratio"]
    for _ in range(1000):  # the feet must not overlap: stance width >= foot width + 3 cm
        if values["stance_width"] >= foot_w + 0.03:
            break
        values["stance_width"] = _draw(rng.uniform(), by["stance_width"], exclude, exclusion)
    else:  # pragma: no cover - the range's low end leaves room for the widest foot
        raise ValidationError("sample_performers: no stance width clears the sampled foot width")
    mirrored = bool(values["mirrored"])
    mass = body_mass_from_height(height, REFERENCE_BMI * values["bmi_scale"])
    kw = {f: values[f] for f in _SUBJECT_FIELDS}
    left = bool(values["left_dominant"])
    if mirrored:  # the subject performs the unmirrored take
        kw["lateral_bias"] = -kw["lateral_bias"]
        left = not left
    behaviour_seed = int(rng.integers(0, 2**31 - 1))
    pad_seed = int(rng.integers(0, 2**31 - 1))
    name = f"virtual-{int(seed)}-{int(index):03d}"
    subject = Subject(name=name, height=height, mass=mass, dominant="left" if left else "right",
                      seed=behaviour_seed, **kw)
    return VirtualPerformer(name, int(index), behaviour_seed, pad_seed, tuple(sorted(values.items())), subject,
                            _pad_params(values, mass, pad_params))


def sample_performers(n: int, seed: int = 0, ranges: Sequence[ParameterRange] = PERFORMER_RANGES,
                      exclude: Sequence[Subject] = (TEST_SUBJECT,), exclusion: float = DEFAULT_EXCLUSION,
                      pad_params: PadModelParams | None = None) -> tuple[VirtualPerformer, ...]:
    """``n`` virtual performers from ``seed`` (:func:`sample_performer` for ``index`` 0 .. n-1).

    >>> a = sample_performers(3, seed=7)
    >>> b = sample_performers(5, seed=7)
    >>> a == b[:3] and len({p.name for p in b}) == 5
    True
    """
    if int(n) != n or n < 0:
        raise ValidationError(f"sample_performers: n must be a whole number >= 0, got {n!r}")
    return tuple(sample_performer(k, seed, ranges, exclude, exclusion, pad_params) for k in range(int(n)))
