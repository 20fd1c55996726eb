"""Per-pad-frame features: feet, centre of pressure, contact areas, Hu moments, ankles.

Scope: turn ``uint8`` pad frames ``(T, rows, cols)`` into the paper's 10-vector
per frame (Yin & Pai 2003, §4.2) and the by-products later stages use (foot
labels, per-foot COP, ankle estimates), through two paths that give identical
results: :func:`extract_features` (batch) and :func:`step` (streaming).

The 10-vector, in this order (:data:`VECTOR_NAMES`)::

    [cop_vx, cop_vz, area_left, area_right, hu1, hu2, hu3, hu4, hu5, hu6]

followed by default (``FeatureParams.load_features``, beyond the paper) by
two load features (:data:`LOAD_NAMES`) from each foot's vertical force
(``FeatureSet.foot_force``: the calibrated pressure of its sensels times the
sensel area)::

    [load_share_left, load_total]

``load_share_left`` = F_left / (F_left + F_right) (0.5 on an empty pad) is
where the body weight is: a weight transfer moves it, a lifted foot takes it
to 0 or 1, whatever the foot's size; ``load_total`` is the total force
relative to the user's standing load (the mean over the first
``load_calibration_frames`` loaded frames, the running mean before that; 0 on
an empty pad): it dips and peaks in a squat (F = m(g + y''), §4.2's physics)
and drops to 0 in a hop's flight. Both are unit-free and need no body
weight, so they compare across users. The paper's features see neither: the
areas count sensels, not load, and the Hu moments are normalized by the
image's total. Measured (recognition with the committed defaults, paper's
matcher, quiet variance floor 1e-4 as then): the default benchmark 0.31 ->
0.47 with false alarms 59 -> 3; HDM05 same subject 0.54 -> 0.57 (footwork
0.70 -> 0.74), cross subject 0.29 -> 0.30 (footwork 0.44 -> 0.49), both
scored by the nearest template (the sessions of ``experiments/real_mocap.py``
through :func:`footsee.protocols.run_protocol`).

Then (``FeatureParams.offset_features``, beyond the paper) two COP-offset
features (:data:`OFFSET_NAMES`)::

    [cop_offset_x, cop_offset_z]

the overall COP (world ``x, z``, metres) minus a slow reference: the
exponential mean of the COP over the loaded frames so far, time constant
``offset_time`` (4 s; the first loaded frame is its own reference; a frame
without contact holds the last loaded frame's COP against the reference,
which moves only on loaded frames; 0 before any contact).
The paper's COP velocity shows a weight shift only while it happens, as a
few noisy frames; the offset shows where the weight *is* for as long as it
stays there (on the support foot during a kick or a knee lift, forward in a
deposit, behind in a lie-down), and the slow reference follows a user who
moves on the pad. The price: after a long excursion the reference has moved
with it, so the offset lingers (decaying with ``offset_time``) once the COP
is back. Measured (hat matcher, recognizer defaults; the HDM05 sessions of
``experiments/real_mocap.py`` through :func:`footsee.protocols.run_protocol`,
without -> with): same subject 0.592 -> 0.610 (footwork 0.756 -> 0.808,
false alarms 40 -> 45), cross subject (its defaults: quiet normalization,
label scores over 3) 0.404 -> 0.422 (footwork 0.603 -> 0.622, false alarms
33 -> 40); the default benchmark 0.67 -> 0.67 (false alarms 5 -> 2). Other
time constants: 2 s / infinite (a fixed reference at the first loaded
frame) HDM05 same subject 0.614 / 0.596 (footwork 0.808 / 0.801), cross
subject 0.415 / 0.404 (0.615 / 0.603); the default benchmark at 1 / 2 / 8 /
16 s / infinite 0.68 / 0.68 / 0.64 / 0.66 / 0.69. A fixed reference would
also not follow a user who steps somewhere else and stays. Other
candidates, measured offline (:mod:`footsee.ceiling`'s nearest whole
segment, HDM05 same subject on an older cache of those sessions, footwork
0.776 without): the left-right and front-back distance between the feet
0.795, per-foot COP relative to the overall COP 0.788, a COP velocity over
three frames 0.801 (the offset with a fixed reference: 0.801); not adopted.

``FeatureParams(load_features=False, offset_features=False)`` gives the
paper's 10-vector exactly.

Foot segmentation (§4.2, "the peak-pressure sensel and its neighbourhood
inside a foot-sized box is one foot; the peak of the rest is the other"),
in detail -- :func:`segment_frame`:

1. *Loaded* sensels have a level ``>= params.contact_level``. Loaded sensels
   are grouped into connected components (:func:`scipy.ndimage.label`,
   4-neighbour by default, ``params.connectivity``).
2. *Seed*: the highest loaded sensel not yet assigned (ties: first in row-major
   order). Its component is ``C``.
3. *Box placement*: among the foot-sized boxes (``box_length`` front-back x
   ``box_width`` left-right, converted to sensels with the pad pitch) that
   contain the seed with their centre at most a quarter box width left or
   right of it, take the one holding the most loaded pressure (ties: the box
   whose centre is nearest the seed, then the front-most / left-most). A box
   centred on the seed would cut off the toes whenever the peak is at the
   heel; this placement slides the box along the foot instead, and also over
   a foot that falls apart into pieces (heel, midfoot, toes) at the pad's
   resolution. The left-right limit keeps the box on the seed's foot when
   the other foot is close beside it.
4. *Membership*: the foot is the loaded sensels inside the box that belong to
   ``C``, or to another component of which at least half the sensels lie
   inside the box (detached toes, islands of the same foot). A component that
   lies mostly outside the box -- typically the other foot's toes poking into
   it -- is not swallowed.
5. A region with fewer than ``params.min_foot_sensels`` sensels is noise: it
   is dropped and the next seed is tried (at most :data:`MAX_SEEDS` seeds).
   The first accepted region is foot A, the second (seeded from the peak of
   what A left) foot B. Sensels in neither foot are ignored (noise) and take
   no part in any feature.
6. *Split by the nearer foot* (``params.segmentation="nearest"``, default;
   ``"box"`` stops after step 5), when two feet were found. The box alone
   fails where the feet touch (one component: the box cuts the merged blob
   wherever its edge falls) or lie close beside each other with staggered
   heels, as in a cross-over step (the box, 0.13 m wide, swallows pieces of
   the other foot; and a box pulled towards the other foot's load leaves
   part of its own foot to neither). So the loaded sensels of the
   components that A or B touch are re-split between the two feet, like
   two-means clustering with a foot-shaped metric: a sensel ``(r, c)`` is
   nearer the foot whose geometric centroid ``(r_f, c_f)`` gives the smaller
   ``((r - r_f) / H)**2 + ((c - c_f) / W)**2`` (``H x W`` the box in
   sensels: a foot is long front-back and narrow left-right, and the user
   faces the front edge).

   * A component holding sensels of both feet is split sensel by sensel if
     it is too big for one foot -- a principal-axis variance above that of a
     uniform ``H x W`` box (``H**2 / 12`` along, ``W**2 / 12`` across) -- or
     if the foot with fewer sensels in it has at least
     ``min_foot_sensels`` sensels elsewhere (its toes or heel reach into the
     other foot's component). Otherwise (the edge of one foot wider than its
     box, taken by the second box) it is not split.
   * Any other component moves whole: a seed's component stays with its
     foot; the rest (islands) go to the foot that most of their sensels are
     nearer.

   The centroids are recomputed and the split repeated until it no longer
   changes (at most :data:`MAX_SPLIT_ITERATIONS` times); a split that would
   leave a foot with fewer than ``min_foot_sensels`` sensels is not made.
   Feet apart keep the box's segmentation, plus any part of their own
   component the box left out.

Left/right (the user faces the front edge, row 0; column 0 is the user's
left), ``params.left_right``:

* ``"continuity"`` (default): a foot that stays down keeps its label. With
  two feet, the labelling (facing order, or crossed) is the one whose feet
  overlap more sensels of the same label in the previous frame; with no
  overlap either way (both feet new) the facing order holds: the foot with
  the smaller mean column is left. A single foot takes the label it overlaps
  more in the previous frame. So in a cross-over step the stance foot keeps
  its label and the swing foot, landing beyond it, takes the other one --
  the paper's single-foot continuity carried through the landing. The way
  back from a wrong labelling: two feet that both continue from the
  previous frame and whose centroids lie more than ``params.max_cross_width``
  apart left-right take the facing order (a crossing foot lands just beyond
  the stance foot, the legs crossed), so an error lasts at most until the
  next ordinary stance; a wider crossing is relabelled from its second frame
  on, as by the facing rule.
* ``"facing"`` (the paper's rule, §4.2): with two feet, the one with the
  smaller mean column is left, also in a cross-over step.

In both, a single foot with no overlap in the previous frame (e.g. after a
frame with no foot) takes the label of the nearer (geometric-centroid
distance in sensels) of the two feet of the last frame where two feet were
seen; with no such frame yet, it is left if its centroid lies left of the
pad's centre line (``col < (cols - 1) / 2``), right otherwise. That memory
and the previous frame's labels are the streaming state
(:class:`FeatureState`).

Measured on the default test sessions (simulator ground truth; a frame
agrees when >= 90 % of the sensels both call loaded carry the same foot),
four sessions x two pad-noise seeds, each with two cross-over steps:
the paper's rule (``segmentation="box"``, ``left_right="facing"``) agrees on
0.963-0.968 of the loaded frames, every miss a cross-over step (the
crossed feet labelled in facing order, or, where they touch, cut by the
box); box + continuity 0.968-0.985 (a wrong cut at a landing is carried
on); nearest split + facing 0.963-0.968; the default (nearest split +
continuity) 1.000 on all eight. On the 10-vector only the cross-over frames
change (66 of 2035 in session 1); the default benchmark's recognition rate
and false alarms are the same with either rule.

Ankle (§4.2): the rounded centroid of the rear-most ``params.ankle_rows``
rows of a foot in full contact (loaded length at least
``full_contact_fraction`` of the box). Both are measured on the foot's body:
its sensels without *specks*, the sensels of components of the loaded
sensels smaller than ``min_foot_sensels`` (a single noise sensel that the box
takes in behind the heel would otherwise become the rear-most row). Specks
inside a foot's box still count in its area, COP and Hu moments.

Hu moments (Hu 1962; skimage's ``moments_central -> moments_normalized ->
moments_hu``) are computed vectorized over frames from exact integer raw
moments, re-centred on the integer sensel nearest the centroid before the
fractional shift. That makes them bitwise invariant to integer shifts, keeps
them accurate for near-symmetric images (no catastrophic cancellation), and
makes batch and streaming results bitwise equal. Exactness needs
``3 * levels * rows * cols * max(rows, cols)**3 < 2**53`` (pads up to about
400 x 400 sensels at 255 levels); beyond that results are still accurate to
rounding, and batch and streaming may differ in the last bits.

Hu image (``params.hu_source``), always of both feet with the noise removed:

* ``"relative"`` (default): the levels divided by their pressure-weighted mean
  ``sum(p**2) / sum(p)``, so the image sums to the *effective contact area*
  ``sum(p)**2 / sum(p**2)`` (a participation ratio, little moved by faint edge
  sensels). Unit-free: a calibration or body-weight factor cancels exactly,
  the normalisation behaves like an area (as for a binary image), and the
  moments still see where the load sits (weight transfers change them).
* ``"pressure"``: the raw levels, as in the paper. Raw Hu 1..6 scale with the
  pressure unit as ``c**-1, c**-2, c**-3, c**-3, c**-6, c**-4``
  (``../shared/data/MANIFEST.md``), so a database and a session must share
  the calibration and the performer's weight.
* ``"contact"``: the binary contact image: pure shape, blind to load shifts.

Why ``"relative"``: for 200 synthetic stances (footprint-shaped pressure, one
or both feet, random width, stagger, toe-out and load share; paper pad) we
measured, per Hu moment, the spread across stances over the RMS change caused
by a nuisance (a signal-to-noise ratio, after the signed log; higher is
better). Sub-sensel shift of the feet: relative 56-170, pressure 60-191,
contact 1-18 (Hu 3..6 of a binary image are dominated by grid effects at
12.7 mm). Pressure x 1.1 (calibration, body weight): relative 178-337,
pressure 2-13. Raw magnitudes there: pressure Hu 1 ~1e-2..5e-2 down to Hu 5
~2e-21..6e-9; relative Hu 1 ~0.4..2, Hu 5 ~1e-11..2e2.

Hu scaling (``params.hu_scaling``): ``"signed-log"`` (default) maps
``h -> sign(h) * log10(1 + |h| / eps)`` with ``eps = params.log_eps``:
continuous and odd through 0 (unlike ``sign(h) * log10(|h|)``, which jumps by
~50 between +1e-26 and -1e-26, while in the mixed set above a sub-sensel
shift flipped the sign of Hu 5 and of Hu 6 in ~1/3 of the stances), linear
below ``eps``, logarithmic above. ``eps`` defaults per source
(:data:`DEFAULT_LOG_EPS`) to a compromise between the per-moment optima of
the ratio above (relative: 1e-4..1e-1, default 1e-2; pressure: 1e-12..1e-3,
default 1e-7). ``"raw"`` keeps the raw values. The raw Hu 1..7 are always kept in ``FeatureSet.hu_raw``.
``benchmarks/bench_features.py --hu-study`` reruns the study.

Frames with no foot: areas 0, Hu 0 (raw and scaled), COP velocity 0, COP and
per-foot COP NaN with ``cop_valid`` False, load share 0.5 and total load 0,
COP offset of the last loaded frame's COP against the (unmoved) reference
(0 before any contact); the vector never holds NaN.

Weights: the COP and the ``"pressure"`` image use the pad levels as pressure
(proportional to kPa up to the calibration's half-level offset).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np
from scipy import ndimage

from .errors import ValidationError
from .pressure import PadSpec, PressureSequence

__all__ = [
    "VECTOR_NAMES",
    "LOAD_NAMES",
    "OFFSET_NAMES",
    "MAX_SEEDS",
    "HU_SOURCES",
    "HU_SCALINGS",
    "SEGMENTATIONS",
    "LEFT_RIGHT_RULES",
    "MAX_SPLIT_ITERATIONS",
    "DEFAULT_LOG_EPS",
    "FeatureParams",
    "FeatureState",
    "FrameFeatures",
    "FeatureSet",
    "segment_frame",
    "hu_moments",
    "scale_hu",
    "initial_state",
    "step",
    "batch_step",
    "extract_features",
    "avatar_ankle_on_pad",
]

#: Names of the paper's 10 features per frame, in vector order (§4.2).
VECTOR_NAMES = ("cop_vx", "cop_vz", "area_left", "area_right", "hu1", "hu2", "hu3", "hu4", "hu5", "hu6")
#: Names of the two load features appended when ``FeatureParams.load_features`` (beyond the paper).
LOAD_NAMES = ("load_share_left", "load_total")
#: Names of the two COP-offset features appended when ``FeatureParams.offset_features`` (beyond the paper).
OFFSET_NAMES = ("cop_offset_x", "cop_offset_z")
#: At most this many seeds are tried per frame before giving up on finding two feet.
MAX_SEEDS = 8
HU_SOURCES = ("relative", "pressure", "contact")
HU_SCALINGS = ("signed-log", "raw")
SEGMENTATIONS = ("nearest", "box")
LEFT_RIGHT_RULES = ("continuity", "facing")
#: At most this many rounds of the nearer-foot split (step 6 of the segmentation).
MAX_SPLIT_ITERATIONS = 10
#: Default ``eps`` of the signed log per Hu source (see FeatureParams.hu_log_eps).
DEFAULT_LOG_EPS = MappingProxyType({"relative": 1e-2, "contact": 1e-2, "pressure": 1e-7})

LEFT, RIGHT = 1, 2


def _round_half_up(x):
    """Round to the nearest integer, halves upwards (shift-consistent, unlike banker's rounding)."""
    return np.floor(np.asarray(x, dtype=float) + 0.5)


@dataclass(frozen=True)
class FeatureParams:
    """Parameters of the per-frame features (§4.2).

    Parameters
    ----------
    box_length, box_width
        The foot-sized box in metres, front-back and left-right; converted to
        sensels with the pad pitch (rounded, at least 1). Default 0.30 x 0.13
        m, i.e. 24 x 10 sensels on the paper's 12.7 mm pad.
    full_contact_fraction
        A foot is in full contact when its loaded front-back length (rows) is
        at least this fraction of the box length; only then is its ankle
        estimated.
    contact_level
        Sensels with a level at least this are loaded (1: any contact).
    min_foot_sensels
        Fewer loaded sensels than this in a region make it noise, not a foot.
    connectivity
        1: 4-neighbour components, 2: 8-neighbour (see
        :func:`scipy.ndimage.generate_binary_structure`).
    hu_source
        ``"relative"``, ``"pressure"`` or ``"contact"``: the image of both
        feet the Hu moments are computed on (module docstring).
    hu_scaling
        ``"signed-log"`` or ``"raw"``: how Hu 1..6 enter the vector.
    hu_log_eps
        ``eps`` of the signed log ``sign(h) * log10(1 + |h| / eps)``; None
        picks :data:`DEFAULT_LOG_EPS` for ``hu_source``: 1e-2 for the unit-free
        sources (their Hu 1 is of order 0.3-3), 1e-7 for raw levels (Hu 1..6
        about 1e-2 .. 1e-20 on the paper's pad). Chosen by the signal-to-noise
        study in the module docstring.
    ankle_rows
        How many rear-most rows of a foot give the ankle estimate (paper: 3).
    segmentation
        ``"nearest"`` (default): the paper's box rule, then the two feet's
        sensels re-split by the nearer foot under a foot-shaped metric
        (module docstring, step 6), which separates touching feet.
        ``"box"``: the box rule alone (steps 1-5).
    left_right
        ``"continuity"`` (default): feet that stay down keep their labels,
        also through a cross-over step; ``"facing"``: the paper's rule, the
        foot with the smaller mean column is left (module docstring).
    load_features
        ``True`` (default, beyond the paper): append the two load features
        ``[load_share_left, load_total]`` (:data:`LOAD_NAMES`, module
        docstring) to the paper's 10-vector; ``False``: the paper's 10-vector
        exactly.
    load_calibration_frames
        The user's standing load -- the reference of ``load_total`` -- is the
        mean total force of the first this many loaded frames (default 12:
        the first second of quiet standing every session starts with, §4.1).
    offset_features
        ``True`` (default, beyond the paper): append the two COP-offset
        features ``[cop_offset_x, cop_offset_z]`` (:data:`OFFSET_NAMES`,
        module docstring) after the load features; ``False``: leave them out.
    offset_time
        Seconds, the time constant of the COP offset's reference (an
        exponential mean over loaded frames, weight ``min(1, 1 /
        (offset_time * rate))`` per frame, so any ``offset_time <= 1 / rate``
        makes the offset the COP minus the previous loaded frame's COP);
        ``inf`` keeps the first loaded frame's COP as a fixed reference.
        Default 4 s.
    max_cross_width
        Metres. With ``"continuity"``, two feet that both continue from the
        previous frame with centroids more than this apart left-right are
        labelled in facing order (the way back from a wrong labelling).
        Default 0.13 m (one box width, 10 sensels on the paper's pad): on the
        default sessions crossed feet lie 0.075-0.11 m apart, ordinary
        stances at least 0.22 m.
    """

    box_length: float = 0.30
    box_width: float = 0.13
    full_contact_fraction: float = 0.7
    contact_level: int = 1
    min_foot_sensels: int = 4
    connectivity: int = 1
    hu_source: str = "relative"
    hu_scaling: str = "signed-log"
    hu_log_eps: float | None = None
    ankle_rows: int = 3
    segmentation: str = "nearest"
    left_right: str = "continuity"
    max_cross_width: float = 0.13
    load_features: bool = True
    load_calibration_frames: int = 12
    offset_features: bool = True
    offset_time: float = 4.0

    def __post_init__(self) -> None:
        for name in ("box_length", "box_width", "hu_log_eps", "max_cross_width"):
            v = getattr(self, name)
            if name == "hu_log_eps" and v is None:
                continue
            if not (np.isfinite(v) and v > 0):
                raise ValidationError(f"FeatureParams: {name} must be a positive number, got {v!r}")
        if not (0.0 <= self.full_contact_fraction <= 1.0):
            raise ValidationError(
                f"FeatureParams: full_contact_fraction must be in [0, 1], got {self.full_contact_fraction!r}")
        if not (1 <= int(self.contact_level) <= 255) or int(self.contact_level) != self.contact_level:
            raise ValidationError(f"FeatureParams: contact_level must be an integer level 1..255, got {self.contact_level!r}")
        if int(self.min_foot_sensels) != self.min_foot_sensels or self.min_foot_sensels < 1:
            raise ValidationError(f"FeatureParams: min_foot_sensels must be an integer >= 1, got {self.min_foot_sensels!r}")
        if self.connectivity not in (1, 2):
            raise ValidationError(f"FeatureParams: connectivity must be 1 or 2, got {self.connectivity!r}")
        if self.hu_source not in HU_SOURCES:
            raise ValidationError(f"FeatureParams: hu_source must be one of {HU_SOURCES}, got {self.hu_source!r}")
        if self.hu_scaling not in HU_SCALINGS:
            raise ValidationError(f"FeatureParams: hu_scaling must be one of {HU_SCALINGS}, got {self.hu_scaling!r}")
        if self.left_right not in LEFT_RIGHT_RULES:
            raise ValidationError(f"FeatureParams: left_right must be one of {LEFT_RIGHT_RULES}, got {self.left_right!r}")
        if self.segmentation not in SEGMENTATIONS:
            raise ValidationError(
                f"FeatureParams: segmentation must be one of {SEGMENTATIONS}, got {self.segmentation!r}")
        if int(self.ankle_rows) != self.ankle_rows or self.ankle_rows < 1:
            raise ValidationError(f"FeatureParams: ankle_rows must be an integer >= 1, got {self.ankle_rows!r}")
        if not isinstance(self.load_features, (bool, np.bool_)):
            raise ValidationError(f"FeatureParams: load_features must be True or False, got {self.load_features!r}")
        n = self.load_calibration_frames
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValidationError(f"FeatureParams: load_calibration_frames must be an integer >= 1, got {n!r}")
        if not isinstance(self.offset_features, (bool, np.bool_)):
            raise ValidationError(f"FeatureParams: offset_features must be True or False, got {self.offset_features!r}")
        t = self.offset_time
        if isinstance(t, (bool, np.bool_)) or not isinstance(t, numbers.Real) or not (t > 0):
            raise ValidationError(f"FeatureParams: offset_time must be a positive number of seconds, got {t!r}")

    @property
    def vector_names(self) -> tuple[str, ...]:
        """The names of the vector's columns: :data:`VECTOR_NAMES`, then :data:`LOAD_NAMES` and :data:`OFFSET_NAMES` if used."""
        return VECTOR_NAMES + (LOAD_NAMES if self.load_features else ()) + (OFFSET_NAMES if self.offset_features else ())

    @property
    def n_features(self) -> int:
        """Length of the feature vector (10; 12 or 14 with the load and offset features)."""
        return len(self.vector_names)

    @property
    def log_eps(self) -> float:
        """The signed log's ``eps`` in use (``hu_log_eps`` or the source's default)."""
        return float(DEFAULT_LOG_EPS[self.hu_source] if self.hu_log_eps is None else self.hu_log_eps)

    def box_cells(self, spec: PadSpec) -> tuple[int, int]:
        """The foot box in sensels ``(rows, cols)`` on pad ``spec``."""
        h = max(1, int(_round_half_up(self.box_length / spec.pitch)))
        w = max(1, int(_round_half_up(self.box_width / spec.pitch)))
        return h, w

    def with_(self, **changes) -> "FeatureParams":
        return replace(self, **changes)

    @classmethod
    def paper(cls) -> "FeatureParams":
        """The paper's features (§4.2): the box rule for the feet, left and right by the facing
        direction, the 10-vector (no load or COP-offset features), Hu 1-6 of the pressure image as they are."""
        return cls(segmentation="box", left_right="facing", load_features=False, offset_features=False,
                   hu_source="pressure", hu_scaling="raw")


# ---------------------------------------------------------------------------
# Segmentation (may loop over frames; it carries the left/right memory)
# ---------------------------------------------------------------------------

_STRUCTURES = {k: ndimage.generate_binary_structure(2, k) for k in (1, 2)}


def _structure(connectivity: int) -> np.ndarray:
    return _STRUCTURES[connectivity]


def _grow_foot(levels: np.ndarray, avail: np.ndarray, lab: np.ndarray, n: int, box: tuple[int, int]):
    """One foot region seeded at the peak of ``levels`` over ``avail`` (steps 2-4 of the module rule).

    ``lab``/``n`` are the connected components of ``avail``. Returns the region
    and whether it consists of whole components (then ``lab`` minus the region
    still labels ``avail`` minus the region).
    """
    R, C = levels.shape
    H, W = box
    w = np.where(avail, levels, 0)
    pr, pc = divmod(int(np.argmax(w)), C)
    comp = lab[pr, pc]
    # every box holding the seed lies inside this window
    wr0, wr1 = max(pr - H + 1, 0), min(pr + H, R)
    wc0, wc1 = max(pc - W + 1, 0), min(pc + W, C)
    S = np.zeros((wr1 - wr0 + 1, wc1 - wc0 + 1), dtype=np.int64)
    S[1:, 1:] = w[wr0:wr1, wc0:wc1].astype(np.int64).cumsum(0).cumsum(1)
    r0 = np.arange(pr - H + 1, pr + 1)
    c0 = np.arange(pc - W + 1, pc + 1)
    ra, rb = np.maximum(r0, wr0) - wr0, np.minimum(r0 + H, wr1) - wr0
    ca, cb = np.maximum(c0, wc0) - wc0, np.minimum(c0 + W, wc1) - wc0
    mass = S[rb][:, cb] - S[ra][:, cb] - S[rb][:, ca] + S[ra][:, ca]
    # box centre vs seed in doubled units (integers); left-right at most a quarter box width
    dr2 = (2 * r0 + H - 1 - 2 * pr) ** 2
    dc = 2 * c0 + W - 1 - 2 * pc
    mass = np.where((2 * np.abs(dc) <= W)[None, :], mass, -1)
    # ties: the box whose centre is nearest the seed, then the first (front-most, left-most)
    d2 = dr2[:, None] + (dc ** 2)[None, :]
    d2 = np.where(mass == mass.max(), d2, 4 * (H * H + W * W) + 1)
    i, j = divmod(int(np.argmin(d2)), W)
    br0, br1, bc0, bc1 = ra[i] + wr0, rb[i] + wr0, ca[j] + wc0, cb[j] + wc0
    sub = lab[br0:br1, bc0:bc1]
    counts_in = np.bincount(sub.ravel(), minlength=n + 1)
    counts_all = np.bincount(lab.ravel(), minlength=n + 1)
    member = 2 * counts_in >= counts_all
    member[0] = False
    member[comp] = True
    region = np.zeros((R, C), dtype=bool)
    region[br0:br1, bc0:bc1] = member[sub]
    whole = bool(np.all(counts_in[member] == counts_all[member]))
    return region, whole


def _centroid(mask: np.ndarray) -> tuple[float, float]:
    r, c = np.nonzero(mask)
    return float(r.mean()), float(c.mean())


def _peak(levels: np.ndarray, mask: np.ndarray) -> tuple[int, int]:
    """The highest sensel of ``mask`` (ties: first in row-major order): the seed that grew it."""
    return divmod(int(np.argmax(np.where(mask, levels.astype(np.int32), -1))), levels.shape[1])


def _split_nearest(a: np.ndarray, b: np.ndarray, levels: np.ndarray, components: tuple[np.ndarray, int],
                   box: tuple[int, int], min_sensels: int) -> tuple[np.ndarray, np.ndarray]:
    """Re-split feet ``a`` and ``b`` by the nearer foot under the foot-shaped metric (step 6).

    Two-means over the loaded sensels of the components that ``a`` or ``b``
    touch (also those neither box took), with the distance
    ``((r - r_f) / H)**2 + ((c - c_f) / W)**2`` to each foot's geometric
    centroid ``(r_f, c_f)``. A component holding sensels of both feet is split
    sensel by sensel when it is too big for one foot box or its minority
    foot has a body elsewhere; a seed's component otherwise stays whole with
    its foot; any other component goes whole to the foot most of its sensels
    are nearer.
    """
    H, W = box
    lab, n = components  # of the loaded sensels
    touched = np.zeros(n + 1, dtype=bool)
    touched[lab[a | b]] = True
    touched[0] = False
    sa, sb = lab[_peak(levels, a)], lab[_peak(levels, b)]
    if sa != sb and np.count_nonzero(touched) == 2:
        # the usual case, feet apart: one component each, which the loop below would keep whole
        whole_a, whole_b = lab == sa, lab == sb
        if not np.any(whole_a & b) and not np.any(whole_b & a):
            return whole_a, whole_b
    r, c = np.nonzero(touched[lab])
    comp = lab[r, c]
    rf, cf = r.astype(np.float64), c.astype(np.float64)
    size = np.bincount(comp, minlength=n + 1)
    in_a, in_b = a[r, c], b[r, c]
    # A component a foot box could hold -- principal variances within those of
    # a uniform H x W box -- is one foot (e.g. a foot wider than the box, whose
    # edge the box cut off): it is not split.
    cs = np.maximum(size, 1)
    mr, mc = np.bincount(comp, rf, n + 1) / cs, np.bincount(comp, cf, n + 1) / cs
    vr = np.bincount(comp, rf * rf, n + 1) / cs - mr * mr
    vc = np.bincount(comp, cf * cf, n + 1) / cs - mc * mc
    vrc = np.bincount(comp, rf * cf, n + 1) / cs - mr * mc
    mean, dev = 0.5 * (vr + vc), np.sqrt(0.25 * (vr - vc) ** 2 + vrc * vrc)
    fits = (mean + dev <= H * H / 12.0) & (mean - dev <= W * W / 12.0)
    # A component holding sensels of both feet is split when it is too big for
    # one foot, or when the foot with fewer sensels in it has a body of its own
    # elsewhere (its toes or heel reach into the other foot's component); not
    # when that minority is all there is of a foot (the edge of a foot wider
    # than its box, which the second box took).
    na, nb = np.bincount(comp, in_a, n + 1), np.bincount(comp, in_b, n + 1)
    minority_elsewhere = np.where(na <= nb, np.count_nonzero(in_a) - na, np.count_nonzero(in_b) - nb)
    split = (na > 0) & (nb > 0) & (~fits | (minority_elsewhere >= min_sensels))
    owner = np.zeros(n + 1, dtype=np.int8)  # 0: goes whole to the nearer foot; 1 / 2: stays with A / B
    if sa != sb:
        owner[sa], owner[sb] = (0 if split[sa] else 1), (0 if split[sb] else 2)
    for _ in range(MAX_SPLIT_ITERATIONS):
        ra, ca = rf[in_a].mean(), cf[in_a].mean()
        rb, cb = rf[in_b].mean(), cf[in_b].mean()
        near_a = ((rf - ra) / H) ** 2 + ((cf - ca) / W) ** 2 <= ((rf - rb) / H) ** 2 + ((cf - cb) / W) ** 2
        whole_a = np.where(owner == 0, 2 * np.bincount(comp, near_a, n + 1) >= size, owner == 1)
        new = np.where(split[comp], near_a, whole_a[comp])
        k = int(np.count_nonzero(new))
        if k < min_sensels or new.size - k < min_sensels:
            break
        done = np.array_equal(new, in_a) and np.array_equal(~new, in_b)
        in_a, in_b = new, ~new
        if done:
            break
    fa, fb = np.zeros_like(a), np.zeros_like(b)
    fa[r[in_a], c[in_a]] = True
    fb[r[in_b], c[in_b]] = True
    return fa, fb


def _overlap(mask: np.ndarray, prev: np.ndarray | None, side: int) -> int:
    return 0 if prev is None else int(np.count_nonzero(mask & (prev == side)))


def segment_frame(frame, spec: PadSpec | None = None, params: FeatureParams | None = None, last_pair=None,
                  prev_labels=None):
    """Find and label the feet of one pad frame (§4.2; rule in the module docstring).

    Parameters
    ----------
    frame
        ``(rows, cols)`` integer levels.
    spec, params
        Pad and feature parameters (defaults: the paper's pad, default params).
    last_pair
        ``((row, col) left, (row, col) right)`` geometric centroids of the feet
        in the last frame where two feet were seen, or None.
    prev_labels
        The previous frame's labels ``(rows, cols)`` (0 none, 1 left, 2
        right), or None: the continuity of ``params.left_right="continuity"``.

    Returns
    -------
    labels : ndarray of int8, ``(rows, cols)``
        0 none / noise, 1 left foot, 2 right foot.
    last_pair
        The updated memory (changed only by a frame with two feet).
    """
    spec = spec or PadSpec()
    params = params or FeatureParams()
    labels, last_pair, _ = _segment(frame, spec, params, last_pair, prev_labels)
    return labels, last_pair


def _segment(frame, spec: PadSpec, params: FeatureParams, last_pair, prev_labels):
    """:func:`segment_frame`, also returning the frame's *specks*: loaded sensels in components of
    fewer than ``min_foot_sensels`` sensels (left out of a foot's body for the ankle)."""
    levels = np.asarray(frame)
    if levels.shape != spec.shape:
        raise ValidationError(f"segment_frame: frame must have shape {spec.shape}, got {levels.shape}")
    prev = None
    if prev_labels is not None and params.left_right == "continuity":
        prev = np.asarray(prev_labels)
        if prev.shape != spec.shape:
            raise ValidationError(f"segment_frame: prev_labels must have shape {spec.shape}, got {prev.shape}")
    box = params.box_cells(spec)
    structure = _structure(params.connectivity)
    min_sensels = int(params.min_foot_sensels)
    loaded = levels >= params.contact_level
    specks = np.zeros(spec.shape, dtype=bool)
    avail = loaded
    feet: list[np.ndarray] = []
    lab = components = None
    for _ in range(MAX_SEEDS):
        if len(feet) == 2 or not avail.any():
            break
        if lab is None:
            lab, n = ndimage.label(avail, structure=structure)
            if components is None:  # the loaded sensels' components
                components = (lab, n)
                specks = (np.bincount(lab.ravel(), minlength=n + 1) < min_sensels)[lab] & loaded
        region, whole = _grow_foot(levels, avail, lab, n, box)
        if int(region.sum()) >= params.min_foot_sensels:
            feet.append(region)
        # removing whole components keeps the labels valid; a cut component must be relabelled
        lab = np.where(region, 0, lab) if whole else None
        avail = avail & ~region
    if len(feet) == 2 and params.segmentation == "nearest":
        feet = list(_split_nearest(feet[0], feet[1], levels, components, box, min_sensels))
    labels = np.zeros(spec.shape, dtype=np.int8)
    if len(feet) == 2:
        ca, cb = _centroid(feet[0]), _centroid(feet[1])
        if cb[1] < ca[1]:  # facing order: the smaller mean column is left
            feet = feet[::-1]
            ca, cb = cb, ca
        if prev is not None:
            # Feet that stay down keep their labels (a cross-over step lands
            # the swing foot beyond the stance foot) ...
            keep = _overlap(feet[0], prev, LEFT) + _overlap(feet[1], prev, RIGHT)
            cross = _overlap(feet[0], prev, RIGHT) + _overlap(feet[1], prev, LEFT)
            # ... unless both continue and stand too far apart to be crossed: the way back.
            apart = (cb[1] - ca[1]) * spec.pitch > params.max_cross_width
            continuing = bool(np.any(feet[0] & (prev > 0)) and np.any(feet[1] & (prev > 0)))
            if cross > keep and not (apart and continuing):
                feet = feet[::-1]
                ca, cb = cb, ca
        labels[feet[0]] = LEFT
        labels[feet[1]] = RIGHT
        last_pair = (ca, cb)
    elif len(feet) == 1:
        ol, orr = _overlap(feet[0], prev, LEFT), _overlap(feet[0], prev, RIGHT)
        if ol != orr:
            side = LEFT if ol > orr else RIGHT
        else:
            cr, cc = _centroid(feet[0])
            if last_pair is None:
                side = LEFT if cc < (spec.cols - 1) / 2.0 else RIGHT
            else:
                (lr, lc), (rr, rc) = last_pair[0], last_pair[1]
                dl = (cr - lr) ** 2 + (cc - lc) ** 2
                dr = (cr - rr) ** 2 + (cc - rc) ** 2
                side = LEFT if dl <= dr else RIGHT
        labels[feet[0]] = side
    return labels, last_pair, specks


# ---------------------------------------------------------------------------
# Moments (vectorized over frames)
# ---------------------------------------------------------------------------

def _moments_pq(img: np.ndarray) -> np.ndarray:
    """Raw moments ``M[..., p, q] = sum img * r**p * c**q`` for p, q <= 3 (only p + q <= 3 are used).

    For integer-valued images these sums are exact in float64 whatever the
    summation order (all partial sums are integers below 2**53), so batch and
    streaming results agree bitwise.
    """
    img = np.asarray(img, dtype=np.float64)
    R, C = img.shape[-2:]
    rp = np.arange(R, dtype=np.float64)[:, None] ** np.arange(4)  # (R, 4)
    cp = np.arange(C, dtype=np.float64)[:, None] ** np.arange(4)  # (C, 4)
    return rp.T @ (img @ cp)  # (..., 4, 4)


def _hu_from_raw(M: np.ndarray, mean_level=None) -> np.ndarray:
    """Hu moments 1..7 from raw moments ``M[..., p, q]``; 0 where ``M00 == 0``.

    ``mean_level`` (same leading shape) divides the image before
    normalisation (the ``"relative"`` source): ``nu_pq -> nu_pq * m**((p+q)/2)``.
    """
    N = M[..., 0, 0]
    valid = N > 0
    Ns = np.where(valid, N, 1.0)
    # integer re-centring: exact (float64 integers), consistent under shifts
    r0 = np.floor_divide(2.0 * M[..., 1, 0] + Ns, 2.0 * Ns)
    c0 = np.floor_divide(2.0 * M[..., 0, 1] + Ns, 2.0 * Ns)
    r0 = np.where(valid, r0, 0.0)
    c0 = np.where(valid, c0, 0.0)
    pr = [np.ones_like(r0), -r0, r0 * r0, -(r0 * r0 * r0)]
    pc = [np.ones_like(c0), -c0, c0 * c0, -(c0 * c0 * c0)]
    binom = ((1,), (1, 1), (1, 2, 1), (1, 3, 3, 1))
    m = {}
    for p in range(4):
        for q in range(4 - p):
            s = np.zeros_like(N)
            for i in range(p + 1):
                for j in range(q + 1):
                    s = s + (binom[p][i] * binom[q][j]) * M[..., i, j] * pr[p - i] * pc[q - j]
            m[p, q] = s
    # fractional shift; formulas written mirror-symmetrically in (row, col)
    a = m[1, 0] / Ns
    b = m[0, 1] / Ns
    mu20 = m[2, 0] - m[1, 0] * m[1, 0] / Ns
    mu02 = m[0, 2] - m[0, 1] * m[0, 1] / Ns
    mu11 = m[1, 1] - m[1, 0] * m[0, 1] / Ns
    mu30 = m[3, 0] - 3.0 * a * m[2, 0] + 2.0 * a * a * m[1, 0]
    mu03 = m[0, 3] - 3.0 * b * m[0, 2] + 2.0 * b * b * m[0, 1]
    mu21 = m[2, 1] - 2.0 * a * m[1, 1] - b * m[2, 0] + 2.0 * a * a * m[0, 1]
    mu12 = m[1, 2] - 2.0 * b * m[1, 1] - a * m[0, 2] + 2.0 * b * b * m[1, 0]
    n2 = Ns * Ns
    n3 = n2 * np.sqrt(Ns)
    n20, n02, n11 = mu20 / n2, mu02 / n2, mu11 / n2
    n30, n03, n21, n12 = mu30 / n3, mu03 / n3, mu21 / n3, mu12 / n3
    if mean_level is not None:
        ml = np.where(valid, np.asarray(mean_level, dtype=float), 1.0)
        ml3 = ml * np.sqrt(ml)
        n20, n02, n11 = n20 * ml, n02 * ml, n11 * ml
        n30, n03, n21, n12 = n30 * ml3, n03 * ml3, n21 * ml3, n12 * ml3
    A = n30 - 3.0 * n12
    B = 3.0 * n21 - n03
    S = n30 + n12
    T = n21 + n03
    S2, T2 = S * S, T * T
    d = n20 - n02
    hu = np.stack([
        n20 + n02,
        d * d + 4.0 * (n11 * n11),
        A * A + B * B,
        S2 + T2,
        A * S * (S2 - 3.0 * T2) + B * T * (3.0 * S2 - T2),
        d * (S2 - T2) + 4.0 * n11 * (S * T),
        B * S * (S2 - 3.0 * T2) - A * T * (3.0 * S2 - T2),
    ], axis=-1)
    return np.where(valid[..., None], hu, 0.0)


def _weighted_mean_level(img: np.ndarray, total: np.ndarray) -> np.ndarray:
    """Pressure-weighted mean level ``sum(v**2) / sum(v)`` (exact sums for integer levels)."""
    sq = (img * img).sum(axis=(-2, -1))
    return sq / np.where(total > 0, total, 1.0)


def hu_moments(images, source: str = "pressure") -> np.ndarray:
    """Hu's seven moment invariants of images, vectorized over leading axes.

    Equals ``skimage.measure.moments_hu(moments_normalized(moments_central(img, order=3), 3))``
    on the chosen image (tested to 1e-9 relative), with the first array axis
    as skimage's first coordinate.

    Parameters
    ----------
    images
        ``(..., rows, cols)`` non-negative values (pad levels, masked to the feet).
    source
        ``"pressure"``: the values as they are; ``"contact"``: ``values > 0``;
        ``"relative"``: the values divided by their pressure-weighted mean
        ``sum(v**2) / sum(v)`` (the image then sums to the effective area
        ``sum(v)**2 / sum(v**2)``).

    Returns
    -------
    ndarray ``(..., 7)``; all zeros for an all-zero image.

    Examples
    --------
    A 4 x 2 block: ``nu20 = 10 / 8**2``, ``nu02 = 2 / 8**2``, so Hu 1 = 12/64 and
    Hu 2 = (8/64)**2:

    >>> img = np.zeros((8, 8)); img[2:6, 3:5] = 1.0
    >>> hu_moments(img)[:2].tolist()
    [0.1875, 0.015625]
    """
    if source not in HU_SOURCES:
        raise ValidationError(f"hu_moments: source must be one of {HU_SOURCES}, got {source!r}")
    img = np.asarray(images, dtype=np.float64)
    if img.ndim < 2:
        raise ValidationError(f"hu_moments: images must be at least 2-D (rows, cols), got shape {img.shape}")
    if source == "contact":
        return _hu_from_raw(_moments_pq(img > 0))
    M = _moments_pq(img)
    if source == "pressure":
        return _hu_from_raw(M)
    return _hu_from_raw(M, mean_level=_weighted_mean_level(img, M[..., 0, 0]))


def scale_hu(hu, scaling: str = "signed-log", eps: float = 1e-4) -> np.ndarray:
    """Scale Hu moments for distances: ``sign(h) * log10(1 + |h| / eps)`` or ``"raw"``.

    The signed log is continuous and odd through 0, ~linear below ``eps`` and
    logarithmic above; 0 maps to 0.
    """
    h = np.asarray(hu, dtype=np.float64)
    if scaling == "raw":
        return h.copy()
    if scaling != "signed-log":
        raise ValidationError(f"scale_hu: scaling must be one of {HU_SCALINGS}, got {scaling!r}")
    return np.sign(h) * np.log10(1.0 + np.abs(h) / eps)


# ---------------------------------------------------------------------------
# Per-frame measures from frames + labels (vectorized over frames)
# ---------------------------------------------------------------------------

def _measure(levels: np.ndarray, labels: np.ndarray, specks: np.ndarray, spec: PadSpec, params: FeatureParams) -> dict:
    """Everything but the COP velocity, for frames ``(T, R, C)``, their labels and specks."""
    T, R, C = levels.shape
    H, _ = params.box_cells(spec)
    lv = levels.astype(np.float64)
    rr = np.arange(R, dtype=np.float64)
    cc = np.arange(C, dtype=np.float64)
    feet = labels > 0
    w = np.where(feet, lv, 0.0)
    # overall COP (level-weighted centroid of both feet)
    m00 = w.sum(axis=(1, 2))
    cop_valid = m00 > 0
    ms = np.where(cop_valid, m00, 1.0)
    cop_r = np.where(cop_valid, (w.sum(axis=2) @ rr) / ms, np.nan)
    cop_c = np.where(cop_valid, (w.sum(axis=1) @ cc) / ms, np.nan)
    x, z = spec.cell_to_world(cop_r, cop_c)
    cop = np.stack([x, z], axis=-1)
    # per foot
    present = np.zeros((T, 2), dtype=bool)
    areas = np.zeros((T, 2))
    force = np.zeros((T, 2))
    newton_per_level = spec.kpa_per_level * 1000.0 * spec.sensel_area
    foot_cop = np.full((T, 2, 2), np.nan)
    ankle_cell = np.full((T, 2, 2), np.nan)
    ankle_valid = np.zeros((T, 2), dtype=bool)
    n_ank = int(params.ankle_rows)
    for k, lab in enumerate((LEFT, RIGHT)):
        mk = labels == lab
        cnt = mk.sum(axis=(1, 2))
        pk = cnt > 0
        present[:, k] = pk
        areas[:, k] = cnt * spec.sensel_area
        # spec.to_kpa summed over the foot, from exact integer sums: (sum of levels - count / 2) kPa/level
        lsum = np.where(mk, levels, 0).sum(axis=(1, 2), dtype=np.int64)
        force[:, k] = (lsum - 0.5 * cnt) * newton_per_level
        wk = np.where(mk, lv, 0.0)
        s = wk.sum(axis=(1, 2))
        ss = np.where(pk, s, 1.0)
        fr = np.where(pk, (wk.sum(axis=2) @ rr) / ss, np.nan)
        fc = np.where(pk, (wk.sum(axis=1) @ cc) / ss, np.nan)
        fx, fz = spec.cell_to_world(fr, fc)
        foot_cop[:, k, 0], foot_cop[:, k, 1] = fx, fz
        # ankle: rear-most rows (largest row indices) of a foot's body in full contact
        body = mk & ~specks  # no noise specks in the box behind the heel
        pb = body.any(axis=(1, 2))
        rows_on = body.any(axis=2)  # (T, R)
        first = np.argmax(rows_on, axis=1)
        last = R - 1 - np.argmax(rows_on[:, ::-1], axis=1)
        full = pb & ((last - first + 1) >= params.full_contact_fraction * H)
        ri = np.arange(R)
        rear_rows = (ri[None, :] > (last - n_ank)[:, None]) & (ri[None, :] <= last[:, None])
        rear = body & rear_rows[:, :, None]
        rn = rear.sum(axis=(1, 2)).astype(np.float64)
        rns = np.where(full, rn, 1.0)
        ar = _round_half_up((rear.sum(axis=2) @ rr) / rns)
        ac = _round_half_up((rear.sum(axis=1) @ cc) / rns)
        ankle_valid[:, k] = full
        ankle_cell[:, k, 0] = np.where(full, ar, np.nan)
        ankle_cell[:, k, 1] = np.where(full, ac, np.nan)
    ax, az = spec.cell_to_world(ankle_cell[..., 0], ankle_cell[..., 1])
    ankle = np.stack([ax, az], axis=-1)
    # Hu moments of both feet
    if params.hu_source == "contact":
        hu_raw = _hu_from_raw(_moments_pq(feet))
    else:
        M = _moments_pq(w)
        if params.hu_source == "pressure":
            hu_raw = _hu_from_raw(M)
        else:
            hu_raw = _hu_from_raw(M, mean_level=_weighted_mean_level(w, M[:, 0, 0]))
    hu = scale_hu(hu_raw[:, :6], params.hu_scaling, params.log_eps)
    return dict(cop=cop, cop_valid=cop_valid, present=present, areas=areas, foot_force=force, foot_cop=foot_cop,
                ankle=ankle, ankle_cell=ankle_cell, ankle_valid=ankle_valid, hu_raw=hu_raw, hu=hu)


def _velocity(cop: np.ndarray, valid: np.ndarray, prev_cop, rate: float) -> np.ndarray:
    """Finite-difference COP velocity (m/s); 0 where a frame or its predecessor has no contact."""
    T = cop.shape[0]
    prev = np.full((T, 2), np.nan)
    pvalid = np.zeros(T, dtype=bool)
    if T > 1:
        prev[1:] = cop[:-1]
        pvalid[1:] = valid[:-1]
    if T and prev_cop is not None:
        prev[0] = prev_cop
        pvalid[0] = True
    ok = valid & pvalid
    return np.where(ok[:, None], (cop - np.where(ok[:, None], prev, 0.0)) * float(rate), 0.0)


def _load_columns(force: np.ndarray, ref_total: float, ref_n: int, n_cal: int):
    """``[load_share_left, load_total]`` for frames ``(T, 2)`` of per-foot force, and the new reference sums.

    The reference is the running mean total force of the first ``n_cal``
    loaded frames (the current frame included, so the first loaded frame has
    ``load_total`` 1); sums run sequentially from the state's, so batch and
    streaming agree bitwise.
    """
    tot = force[:, 0] + force[:, 1]
    loaded = tot > 0
    share = np.where(loaded, force[:, 0] / np.where(loaded, tot, 1.0), 0.5)
    count = ref_n + np.cumsum(loaded)
    use = loaded & (count <= n_cal)
    cum = np.cumsum(np.concatenate([[float(ref_total)], np.where(use, tot, 0.0)]))[1:]
    n_used = np.minimum(count, n_cal)
    ref = np.where(n_used > 0, cum / np.maximum(n_used, 1), 0.0)
    load = np.where(ref > 0, tot / np.where(ref > 0, ref, 1.0), 0.0)
    new_total = float(cum[-1]) if len(tot) else float(ref_total)
    new_n = int(n_used[-1]) if len(tot) else int(ref_n)
    return np.stack([share, load], axis=1), new_total, new_n


def _offset_columns(cop: np.ndarray, valid: np.ndarray, ref, held, alpha: float):
    """``[cop_offset_x, cop_offset_z]`` for frames of COP ``(T, 2)``, and the new reference and held COP.

    A loaded frame's offset is its COP minus the reference before it (the
    first loaded frame is its own reference), then the reference moves towards
    the COP by the fraction ``alpha`` (an exponential mean over loaded frames).
    A frame without contact gives the last loaded COP minus the reference as
    that frame left it (it moves on loaded frames only; 0 before any
    contact). One scalar recurrence serves both paths, so batch and
    streaming agree bitwise.
    """
    T = cop.shape[0]
    out = np.zeros((T, 2))
    rx, rz = (None, None) if ref is None else ref
    hx, hz = (None, None) if held is None else held
    for t in range(T):
        if valid[t]:
            hx, hz = float(cop[t, 0]), float(cop[t, 1])
            if rx is None:
                rx, rz = hx, hz
            out[t] = hx - rx, hz - rz
            rx, rz = rx + alpha * (hx - rx), rz + alpha * (hz - rz)
        elif hx is not None:
            out[t] = hx - rx, hz - rz
    return out, (None if rx is None else (rx, rz)), (None if hx is None else (hx, hz))


# ---------------------------------------------------------------------------
# Data types
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class FeatureState:
    """The streaming state of :func:`step`: small and immutable.

    ``last_pair``: geometric centroids ``((row, col) left, (row, col) right)``
    of the feet in the last frame where two feet were seen (or None);
    ``prev_cop``: the previous frame's overall COP ``(x, z)`` if it had
    contact, else None; ``n_frames``: frames seen; ``prev_labels``: the
    previous frame's labels as int8 bytes (row-major, :attr:`previous_labels`
    decodes them) when it had a foot and ``params.left_right`` is
    ``"continuity"``, else None (bytes keep the state hashable and
    comparable); ``load_ref_total`` / ``load_ref_n``: the sum of total force
    over the first loaded frames and their number (at most
    ``params.load_calibration_frames``), the reference of ``load_total``;
    ``offset_ref`` / ``offset_held``: the reference of the COP offset and the
    last loaded frame's COP (world ``(x, z)``), or None before any contact.
    """

    spec: PadSpec
    params: FeatureParams
    last_pair: tuple | None = None
    prev_cop: tuple | None = None
    n_frames: int = 0
    prev_labels: bytes | None = None
    load_ref_total: float = 0.0
    load_ref_n: int = 0
    offset_ref: tuple | None = None
    offset_held: tuple | None = None

    @property
    def previous_labels(self) -> np.ndarray | None:
        """The previous frame's labels ``(rows, cols)`` int8 (read-only), or None."""
        if self.prev_labels is None:
            return None
        return np.frombuffer(self.prev_labels, dtype=np.int8).reshape(self.spec.shape)


def _label_memory(labels: np.ndarray, params: FeatureParams) -> bytes | None:
    if params.left_right != "continuity" or not labels.any():
        return None
    return np.ascontiguousarray(labels, dtype=np.int8).tobytes()


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class FrameFeatures:
    """Features of one pad frame (one row of a :class:`FeatureSet`).

    Foot axes are ordered (left, right). World coordinates are ``(x, z)`` in
    metres; cell coordinates ``(row, col)``.
    """

    vector: np.ndarray        # (10,); (12,) / (14,) with the load / offset features
    cop: np.ndarray           # (2,) world x, z; NaN without contact
    cop_valid: bool
    labels: np.ndarray        # (rows, cols) int8: 0 none, 1 left, 2 right
    foot_present: np.ndarray  # (2,) bool
    foot_cop: np.ndarray      # (2, 2) world; NaN for an absent foot
    areas: np.ndarray         # (2,) m^2
    foot_force: np.ndarray    # (2,) N
    ankle: np.ndarray         # (2, 2) world; NaN unless in full contact
    ankle_cell: np.ndarray    # (2, 2) (row, col); NaN unless in full contact
    ankle_valid: np.ndarray   # (2,) bool
    hu_raw: np.ndarray        # (7,)

    @property
    def cop_velocity(self) -> np.ndarray:
        return self.vector[0:2]


_ARRAY_FIELDS = ("vector", "cop", "cop_valid", "labels", "foot_present", "foot_cop", "areas", "foot_force",
                 "ankle", "ankle_cell", "ankle_valid", "hu_raw")


@dataclass(frozen=True, eq=False)
class FeatureSet:
    """Features of T pad frames (§4.2). Arrays have a leading frame axis.

    Attributes
    ----------
    vector : (T, 10), (T, 12) or (T, 14)
        ``[cop_vx, cop_vz, area_left, area_right, hu1..hu6]`` (:data:`VECTOR_NAMES`),
        Hu scaled per ``params.hu_scaling``, then ``[load_share_left,
        load_total]`` when ``params.load_features``, then ``[cop_offset_x,
        cop_offset_z]`` when ``params.offset_features``
        (``params.vector_names``); never NaN.
    cop : (T, 2)
        Overall COP, world ``(x, z)`` m; NaN where ``cop_valid`` is False.
    cop_valid : (T,) bool
        The frame has at least one foot.
    labels : (T, rows, cols) int8
        0 none / noise, 1 left foot, 2 right foot.
    foot_present : (T, 2) bool
    foot_cop : (T, 2, 2)
        Per-foot COP (left, right) x world ``(x, z)``; NaN for an absent foot.
    areas : (T, 2)
        Contact area (left, right) in m^2.
    foot_force : (T, 2)
        Vertical force (left, right) in N: the calibrated pressure
        (:meth:`~footsee.pressure.PadSpec.to_kpa`) of the foot's sensels times
        the sensel area.
    ankle, ankle_cell : (T, 2, 2)
        Ankle estimates in world ``(x, z)`` and pad ``(row, col)`` (integers
        stored as float); NaN unless ``ankle_valid``.
    ankle_valid : (T, 2) bool
        The foot is in full contact.
    hu_raw : (T, 7)
        Raw Hu moments 1..7 of ``params.hu_source``'s image (0 without contact).
    spec, params
        The pad and the parameters used.
    """

    vector: np.ndarray
    cop: np.ndarray
    cop_valid: np.ndarray
    labels: np.ndarray
    foot_present: np.ndarray
    foot_cop: np.ndarray
    areas: np.ndarray
    foot_force: np.ndarray
    ankle: np.ndarray
    ankle_cell: np.ndarray
    ankle_valid: np.ndarray
    hu_raw: np.ndarray
    spec: PadSpec = field(default_factory=PadSpec)
    params: FeatureParams = field(default_factory=FeatureParams)

    def __post_init__(self) -> None:
        T = np.asarray(self.vector).shape[0]
        R, C = self.spec.shape
        shapes = {
            "vector": (T, self.params.n_features), "cop": (T, 2), "cop_valid": (T,), "labels": (T, R, C),
            "foot_present": (T, 2), "foot_cop": (T, 2, 2), "areas": (T, 2), "foot_force": (T, 2), "ankle": (T, 2, 2),
            "ankle_cell": (T, 2, 2), "ankle_valid": (T, 2), "hu_raw": (T, 7),
        }
        for name, shape in shapes.items():
            a = np.asarray(getattr(self, name))
            if a.shape != shape:
                raise ValidationError(f"FeatureSet: {name} must have shape {shape}, got {a.shape}")
            object.__setattr__(self, name, _frozen(a))
        if self.labels.dtype != np.int8:
            raise ValidationError(f"FeatureSet: labels must be int8, got {self.labels.dtype}")
        if not np.all(np.isfinite(self.vector)):
            t = int(np.argwhere(~np.isfinite(self.vector))[0, 0])
            raise ValidationError(f"FeatureSet: vector of frame {t} is not finite")

    def __len__(self) -> int:
        return int(self.vector.shape[0])

    @property
    def cop_velocity(self) -> np.ndarray:
        """(T, 2) COP velocity in m/s (the vector's first two columns)."""
        return self.vector[:, 0:2]

    @property
    def hu(self) -> np.ndarray:
        """(T, 6) scaled Hu 1..6 (the vector's last six columns)."""
        return self.vector[:, 4:10]

    def frame(self, i: int) -> FrameFeatures:
        """Frame ``i`` as :class:`FrameFeatures`."""
        return FrameFeatures(**{n: (bool(getattr(self, n)[i]) if n == "cop_valid" else _frozen(getattr(self, n)[i].copy()))
                                for n in _ARRAY_FIELDS})

    @classmethod
    def from_frames(cls, frames, spec: PadSpec, params: FeatureParams) -> "FeatureSet":
        """Stack :class:`FrameFeatures` (e.g. collected from :func:`step`)."""
        frames = list(frames)
        R, C = spec.shape
        empty = {"vector": (0, params.n_features), "cop": (0, 2), "cop_valid": (0,), "labels": (0, R, C),
                 "foot_present": (0, 2), "foot_cop": (0, 2, 2), "areas": (0, 2), "foot_force": (0, 2), "ankle": (0, 2, 2), "ankle_cell": (0, 2, 2),
                 "ankle_valid": (0, 2), "hu_raw": (0, 7)}
        if not frames:
            kw = {n: np.zeros(s, dtype=bool if n in ("cop_valid", "foot_present", "ankle_valid")
                              else np.int8 if n == "labels" else float) for n, s in empty.items()}
        else:
            kw = {n: np.stack([np.asarray(getattr(f, n)) for f in frames]) for n in _ARRAY_FIELDS}
        return cls(**kw, spec=spec, params=params)


# ---------------------------------------------------------------------------
# The two paths
# ---------------------------------------------------------------------------

def _check_frames(frames, spec: PadSpec | None) -> tuple[np.ndarray, PadSpec]:
    if isinstance(frames, PressureSequence):
        if spec is not None and spec != frames.spec:
            raise ValidationError("extract_features: spec differs from the PressureSequence's spec")
        return frames.frames, frames.spec
    spec = spec or PadSpec()
    a = np.asarray(frames)
    if a.ndim == 2:
        a = a[None]
    if a.dtype != np.uint8:
        a = PressureSequence.from_array(a, spec).frames
    elif a.ndim != 3 or a.shape[1:] != spec.shape:
        raise ValidationError(f"extract_features: frames must have shape (T, {spec.rows}, {spec.cols}), got {a.shape}")
    return a, spec


def initial_state(spec: PadSpec | None = None, params: FeatureParams | None = None) -> FeatureState:
    """The state before the first frame: no left/right memory, no previous COP."""
    return FeatureState(spec or PadSpec(), params or FeatureParams())


def _assemble(meas: dict, vel: np.ndarray, load: np.ndarray | None, offset: np.ndarray | None) -> np.ndarray:
    parts = [vel, meas["areas"], meas["hu"]] + ([] if load is None else [load]) + ([] if offset is None else [offset])
    return np.concatenate(parts, axis=1)


def _offsets(state: FeatureState, meas: dict):
    """The COP-offset columns (or None) and the state's new reference and held COP."""
    p = state.params
    if not p.offset_features:
        return None, state.offset_ref, state.offset_held
    alpha = 1.0 / (float(p.offset_time) * float(state.spec.rate))
    return _offset_columns(meas["cop"], meas["cop_valid"], state.offset_ref, state.offset_held, min(alpha, 1.0))


def _loads(state: FeatureState, meas: dict):
    """The load columns (or None) and the state's new reference sums."""
    p = state.params
    if not p.load_features:
        return None, state.load_ref_total, state.load_ref_n
    return _load_columns(meas["foot_force"], state.load_ref_total, state.load_ref_n, int(p.load_calibration_frames))


def step(state: FeatureState, frame) -> tuple[FeatureState, FrameFeatures]:
    """Streaming path: features of one frame and the next state (§4.2).

    Pure: ``state`` is not changed. Gives bitwise the same results as
    :func:`extract_features` over the same frames.
    """
    spec, params = state.spec, state.params
    levels = np.asarray(frame)
    if levels.shape != spec.shape:
        raise ValidationError(f"step: frame {state.n_frames} must have shape {spec.shape}, got {levels.shape}")
    if levels.dtype != np.uint8:
        levels = PressureSequence.from_array(levels, spec).frames[0]
    labels, last_pair, specks = _segment(levels, spec, params, state.last_pair, state.previous_labels)
    meas = _measure(levels[None], labels[None], specks[None], spec, params)
    vel = _velocity(meas["cop"], meas["cop_valid"], state.prev_cop, spec.rate)
    load, ref_total, ref_n = _loads(state, meas)
    offset, oref, oheld = _offsets(state, meas)
    vec = _assemble(meas, vel, load, offset)
    valid = bool(meas["cop_valid"][0])
    out = FrameFeatures(
        vector=_frozen(vec[0]), cop=_frozen(meas["cop"][0]), cop_valid=valid, labels=_frozen(labels),
        foot_present=_frozen(meas["present"][0]), foot_cop=_frozen(meas["foot_cop"][0]),
        areas=_frozen(meas["areas"][0]), foot_force=_frozen(meas["foot_force"][0]), ankle=_frozen(meas["ankle"][0]),
        ankle_cell=_frozen(meas["ankle_cell"][0]), ankle_valid=_frozen(meas["ankle_valid"][0]),
        hu_raw=_frozen(meas["hu_raw"][0]))
    prev = (float(meas["cop"][0, 0]), float(meas["cop"][0, 1])) if valid else None
    return replace(state, last_pair=last_pair, prev_cop=prev, n_frames=state.n_frames + 1,
                   prev_labels=_label_memory(labels, params), load_ref_total=ref_total, load_ref_n=ref_n,
                   offset_ref=oref, offset_held=oheld), out


def batch_step(state: FeatureState, frames) -> tuple[FeatureState, FeatureSet]:
    """Batch path from a state: like T calls of :func:`step`, vectorized over frames.

    Segmentation loops over frames (it carries the left/right memory and the
    previous frame's labels); COP,
    areas, ankles and Hu moments are computed for all frames at once.
    """
    spec, params = state.spec, state.params
    levels, spec = _check_frames(frames, spec)
    T = levels.shape[0]
    labels = np.zeros((T,) + spec.shape, dtype=np.int8)
    specks = np.zeros((T,) + spec.shape, dtype=bool)
    last_pair, prev_labels = state.last_pair, state.previous_labels
    for t in range(T):
        labels[t], last_pair, specks[t] = _segment(levels[t], spec, params, last_pair, prev_labels)
        prev_labels = labels[t] if labels[t].any() else None
    meas = _measure(levels, labels, specks, spec, params)
    vel = _velocity(meas["cop"], meas["cop_valid"], state.prev_cop, spec.rate)
    load, ref_total, ref_n = _loads(state, meas)
    offset, oref, oheld = _offsets(state, meas)
    fs = FeatureSet(vector=_assemble(meas, vel, load, offset), cop=meas["cop"], cop_valid=meas["cop_valid"], labels=labels,
                    foot_present=meas["present"], foot_cop=meas["foot_cop"], areas=meas["areas"],
                    foot_force=meas["foot_force"],
                    ankle=meas["ankle"], ankle_cell=meas["ankle_cell"], ankle_valid=meas["ankle_valid"],
                    hu_raw=meas["hu_raw"], spec=spec, params=params)
    prev, memory = state.prev_cop, state.prev_labels
    if T:
        prev = (float(meas["cop"][-1, 0]), float(meas["cop"][-1, 1])) if meas["cop_valid"][-1] else None
        memory = _label_memory(labels[-1], params)
    return replace(state, last_pair=last_pair, prev_cop=prev, n_frames=state.n_frames + T,
                   prev_labels=memory, load_ref_total=ref_total, load_ref_n=ref_n,
                   offset_ref=oref, offset_held=oheld), fs


def extract_features(frames, spec: PadSpec | None = None, params: FeatureParams | None = None) -> FeatureSet:
    """Batch path: the features of T pad frames (§4.2).

    Parameters
    ----------
    frames
        A :class:`~footsee.pressure.PressureSequence` or a ``(T, rows, cols)``
        array of levels (uint8, or whole numbers 0..255).
    spec
        The pad (default: the sequence's, else the paper's pad).
    params
        :class:`FeatureParams` (default parameters if None).

    Returns
    -------
    FeatureSet
    """
    levels, spec = _check_frames(frames, spec)
    return batch_step(initial_state(spec, params), levels)[1]


def avatar_ankle_on_pad(ankle_world_xz, spec: PadSpec | None = None, rounded: bool = False):
    """Project avatar ankle positions onto the pad: world ``(x, z)`` -> ``(row, col)``.

    Parameters
    ----------
    ankle_world_xz
        ``(..., 2)`` world ``(x, z)`` or ``(..., 3)`` world ``(x, y, z)`` (y dropped).
    spec
        The pad (default: the paper's pad).
    rounded
        Round half up to sensel indices, as the pressure ankle estimate is.

    Returns
    -------
    (row, col)
        Arrays of the leading shape; continuous cell coordinates unless ``rounded``.
    """
    spec = spec or PadSpec()
    p = np.asarray(ankle_world_xz, dtype=float)
    if p.shape[-1] == 3:
        x, z = p[..., 0], p[..., 2]
    elif p.shape[-1] == 2:
        x, z = p[..., 0], p[..., 1]
    else:
        raise ValidationError(f"avatar_ankle_on_pad: last axis must be (x, z) or (x, y, z), got shape {p.shape}")
    row, col = spec.world_to_cell(x, z)
    if rounded:
        row, col = _round_half_up(row), _round_half_up(col)
    return row, col
