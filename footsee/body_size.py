"""Body size read off the pad in quiet stance, and the features normalized by it.

Beyond the paper (which has one performer, §7). Every session starts with
the user standing still on the pad (§4.1), and there the pad sees the feet:
their length and width, how far apart they stand, and the body weight (the
total load). Stature goes with foot length: the foot is 0.152 of stature
(Winter 2009, *Biomechanics and Motor Control of Human Movement*, Fig. 4.1;
ANSUR II gives 0.151-0.154 for women and men). So the first
``calibration_frames`` two-footed frames of a take give its user's
:class:`BodySize` with no label from the user (zero-shot), and the features
that grow with body size are re-expressed in a reference body's units
(:data:`REFERENCE_STATURE`, 1.75 m):

* lengths -- the COP velocities and the COP offsets (``cop_vx``, ``cop_vz``,
  ``cop_offset_x``, ``cop_offset_z``), metres of the user times
  ``REFERENCE_STATURE / stature`` (``lengths="stature"``, default); or, with
  ``lengths="support"``, the left-right ones by the stance width and the
  front-back ones by the foot length (the base of support: a weight shift
  to the side moves the COP across the stance, one forward along the feet);
* contact areas (``area_left``, ``area_right``) times the reference
  body's quiet-stance contact area of a foot over the user's (the mean of
  the two feet's; unlike :mod:`footsee.normalization`'s per-foot ratios it
  keeps a difference between the feet);
* loads -- the feature vector's load features are already unit-free: the
  load share is a ratio of the two feet's forces and the total load is
  relative to the user's own standing load (:mod:`footsee.features`), so
  the weight measured here leaves them unchanged (it is reported, in N and
  as a mass).

Hu moments are scale invariant (normalized central moments) and are left
alone; so is any column this module does not name.

Measurement (:func:`frame_sizes`). In a frame with both feet, each foot's
sensels (the feature stage's foot labels) have a 2 x 2 covariance of their
centres' positions; its eigenvalues ``l1 >= l2`` give the footprint's length
``sqrt(12 (l1 + p^2/12))`` and width ``sqrt(12 (l2 + p^2/12))`` (a uniform
rectangle's, ``p`` the sensel pitch: the sensels' own extent added back).
A footprint is shorter and narrower than the foot (the arch and the toes
carry little); :data:`FOOTPRINT_LENGTH_FRACTION` and
:data:`FOOTPRINT_WIDTH_FRACTION`, measured on the simulator
(``docs/decisions.md``), turn it back into the foot's length and width.
Stance width is the distance between the two feet's centroids; weight the
total vertical force; the contact area the mean of the two feet's (the
reference body's is :data:`CONTACT_AREA_FRACTION` of its foot length times
width, measured on the simulator like the footprint fractions). The user's size is the mean over the first
``calibration_frames`` two-footed frames (the running mean before that, so a
take's first frames are normalized causally; frames before the first
two-footed one use the reference body). A pure streaming stage
(:func:`initial_state`, :func:`step` over :class:`~footsee.features.FrameFeatures`)
and a batch path (:func:`normalize_size` over a
:class:`~footsee.features.FeatureSet`) give identical results.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from .errors import ValidationError
from .features import FeatureSet, FrameFeatures

__all__ = [
    "REFERENCE_STATURE",
    "FOOT_LENGTH_FRACTION",
    "FOOT_WIDTH_FRACTION",
    "FOOTPRINT_LENGTH_FRACTION",
    "FOOTPRINT_WIDTH_FRACTION",
    "CONTACT_AREA_FRACTION",
    "LENGTH_X_NAMES",
    "LENGTH_Z_NAMES",
    "AREA_NAMES",
    "BodySize",
    "BodySizeParams",
    "BodySizeState",
    "reference_size",
    "frame_sizes",
    "estimate_body_size",
    "size_factors",
    "initial_state",
    "step",
    "normalize_size",
    "size_features",
    "NO_SIZE",
]

GRAVITY = 9.81
#: The body the normalized features are expressed in (the database performer's stature, m).
REFERENCE_STATURE = 1.75
#: Foot length and width over stature (Winter 2009, Fig. 4.1; the common skeleton's proportions).
FOOT_LENGTH_FRACTION = 0.152
FOOT_WIDTH_FRACTION = 0.055
#: Footprint (quiet stance, paper pad) over foot length and width, measured on the simulator
#: (default database and test performers; docs/decisions.md, "Body size from the pad").
FOOTPRINT_LENGTH_FRACTION = 1.015
FOOTPRINT_WIDTH_FRACTION = 0.86
#: A foot's quiet-stance contact area over foot length x width, measured the same way.
CONTACT_AREA_FRACTION = 0.62
#: Reference stance width (m): the heel-centre distance of McIlroy & Maki 1997 (0.17 m).
REFERENCE_STANCE = 0.17

#: Feature columns that are lengths along world x (left-right) and z (front-back), and areas.
LENGTH_X_NAMES = ("cop_vx", "cop_offset_x")
LENGTH_Z_NAMES = ("cop_vz", "cop_offset_z")
AREA_NAMES = ("area_left", "area_right")


@dataclass(frozen=True)
class BodySize:
    """A user's size as the pad saw it: foot length and width (m), stance width (m), weight (N) and a
    foot's contact area in quiet stance (m^2).

    ``n_frames``: how many two-footed frames it was measured on (0: a
    reference, not a measurement).
    """

    foot_length: float
    foot_width: float
    stance_width: float
    weight: float
    contact_area: float
    n_frames: int = 0

    @property
    def stature(self) -> float:
        """Stature estimated from the foot length (foot = 0.152 stature)."""
        return self.foot_length / FOOT_LENGTH_FRACTION

    @property
    def mass(self) -> float:
        """Body mass (kg) from the standing load."""
        return self.weight / GRAVITY

    def to_dict(self) -> dict:
        return {"foot_length": self.foot_length, "foot_width": self.foot_width, "stance_width": self.stance_width,
                "weight": self.weight, "contact_area": self.contact_area, "stature": self.stature, "mass": self.mass, "n_frames": self.n_frames}


def reference_size(stature: float = REFERENCE_STATURE) -> BodySize:
    """The reference body: the common skeleton's feet at ``stature``, 0.17 m stance, 70 kg.

    >>> round(reference_size().foot_length, 3), reference_size().n_frames
    (0.266, 0)
    """
    length, width = FOOT_LENGTH_FRACTION * stature, FOOT_WIDTH_FRACTION * stature
    return BodySize(length, width, REFERENCE_STANCE, 70.0 * GRAVITY, CONTACT_AREA_FRACTION * length * width, 0)


@dataclass(frozen=True)
class BodySizeParams:
    """``mode``: ``"size"`` (default) or ``"none"``; ``lengths``: ``"stature"`` or ``"support"`` (module docstring).

    ``calibration_frames``: two-footed frames averaged (default 24: 2 s at
    12 Hz); ``min_foot_sensels``: a foot needs at least this many sensels to
    be measured; ``reference``: the body the features are expressed in.
    """

    mode: str = "size"
    lengths: str = "stature"
    calibration_frames: int = 24
    min_foot_sensels: int = 20
    reference: BodySize = reference_size()

    def __post_init__(self) -> None:
        if self.mode not in ("size", "none"):
            raise ValidationError(f"BodySizeParams: mode must be 'size' or 'none', got {self.mode!r}")
        if self.lengths not in ("stature", "support"):
            raise ValidationError(f"BodySizeParams: lengths must be 'stature' or 'support', got {self.lengths!r}")
        for name in ("calibration_frames", "min_foot_sensels"):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v or v < 1:
                raise ValidationError(f"BodySizeParams: {name} must be a whole number >= 1, got {v!r}")


NO_SIZE = BodySizeParams(mode="none")


def _moments(labels: np.ndarray) -> np.ndarray:
    """Per frame and foot: count and the sums of r, c, rr, cc, rc in sensels, exact integers: ``(T, 2, 6)``.

    Integer sums make a frame's measurement the same bit for bit whether it is
    computed alone (streaming) or among many (batch).
    """
    T, R, C = labels.shape
    r = np.arange(R, dtype=np.int64)
    c = np.arange(C, dtype=np.int64)
    out = np.zeros((T, 2, 6), dtype=np.int64)
    for k, lab in enumerate((1, 2)):
        m = (labels == lab)
        rows, cols = m.sum(axis=2, dtype=np.int64), m.sum(axis=1, dtype=np.int64)  # (T, R), (T, C)
        out[:, k, 0] = rows.sum(axis=1)
        out[:, k, 1] = (rows * r).sum(axis=1)
        out[:, k, 2] = (cols * c).sum(axis=1)
        out[:, k, 3] = (rows * r * r).sum(axis=1)
        out[:, k, 4] = (cols * c * c).sum(axis=1)
        out[:, k, 5] = (np.where(m, r[:, None] * c[None, :], 0)).sum(axis=(1, 2))
    return out


def frame_sizes(labels: np.ndarray, foot_force: np.ndarray, pitch: float,
                min_foot_sensels: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame measurements ``(T, 5)``: footprint length and width (mean of the feet), stance width, weight
    and contact area (mean of the feet).

    Returns ``(values, ok)``: ``ok`` marks the two-footed frames (both feet
    with at least ``min_foot_sensels`` sensels), the only ones measured.
    Lengths are footprints' (not yet divided by the footprint fractions).
    """
    labels = np.asarray(labels)
    if labels.ndim == 2:
        labels = labels[None]
    M = _moments(labels)
    n = M[..., 0]
    ok = np.all(n >= min_foot_sensels, axis=1)
    ns = np.where(n > 0, n, 1).astype(float)
    mr, mc = M[..., 1] / ns, M[..., 2] / ns
    # central second moments from exact integer sums: n^2 var = n S_rr - S_r^2 (no cancellation)
    n2 = ns * ns
    vrr = (M[..., 0] * M[..., 3] - M[..., 1] * M[..., 1]) / n2
    vcc = (M[..., 0] * M[..., 4] - M[..., 2] * M[..., 2]) / n2
    vrc = (M[..., 0] * M[..., 5] - M[..., 1] * M[..., 2]) / n2
    half_tr = 0.5 * (vrr + vcc)
    disc = np.sqrt(np.maximum(0.25 * (vrr - vcc) ** 2 + vrc * vrc, 0.0))
    p2 = pitch * pitch
    length = np.sqrt(12.0 * p2 * np.maximum(half_tr + disc + 1.0 / 12.0, 0.0))
    width = np.sqrt(12.0 * p2 * np.maximum(half_tr - disc + 1.0 / 12.0, 0.0))
    stance = pitch * np.hypot(mr[:, 0] - mr[:, 1], mc[:, 0] - mc[:, 1])
    ff = np.asarray(foot_force, dtype=float).reshape(-1, 2)
    weight = ff[:, 0] + ff[:, 1]
    area = 0.5 * (n[:, 0] + n[:, 1]) * p2
    vals = np.stack([0.5 * (length[:, 0] + length[:, 1]), 0.5 * (width[:, 0] + width[:, 1]), stance, weight, area],
                    axis=1)
    return np.where(ok[:, None], vals, 0.0), ok


def _size(mean: np.ndarray, n: int) -> BodySize:
    return BodySize(float(mean[0]) / FOOTPRINT_LENGTH_FRACTION, float(mean[1]) / FOOTPRINT_WIDTH_FRACTION,
                    float(mean[2]), float(mean[3]), float(mean[4]), int(n))


def estimate_body_size(fs: FeatureSet, params: BodySizeParams | None = None) -> BodySize | None:
    """The user's size from a take's first ``calibration_frames`` two-footed frames (None without any)."""
    p = params or BodySizeParams()
    vals, ok = frame_sizes(fs.labels, fs.foot_force, fs.spec.pitch, p.min_foot_sensels)
    idx = np.flatnonzero(ok)[: p.calibration_frames]
    if idx.size == 0:
        return None
    return _size(vals[idx].mean(axis=0), idx.size)


def _columns(names: Sequence[str], group: Sequence[str]) -> list[int]:
    return [i for i, n in enumerate(names) if n in group]


def size_factors(size: BodySize, params: BodySizeParams | None = None) -> dict[str, float]:
    """The factors the features are multiplied by: ``x`` and ``z`` lengths and ``area``.

    >>> f = size_factors(reference_size())
    >>> f == {"x": 1.0, "z": 1.0, "area": 1.0}
    True
    """
    p = params or BodySizeParams()
    ref = p.reference
    area = ref.contact_area / max(size.contact_area, 1e-12)
    if p.lengths == "stature":
        f = ref.stature / max(size.stature, 1e-12)
        return {"x": f, "z": f, "area": area}
    return {"x": ref.stance_width / max(size.stance_width, 1e-12), "z": ref.foot_length / max(size.foot_length, 1e-12),
            "area": area}


def _apply(X: np.ndarray, names: Sequence[str], fx, fz, fa) -> np.ndarray:
    out = np.array(X, dtype=float, copy=True)
    for group, f in ((LENGTH_X_NAMES, fx), (LENGTH_Z_NAMES, fz), (AREA_NAMES, fa)):
        cols = _columns(names, group)
        if cols:
            out[..., cols] = out[..., cols] * np.asarray(f)[..., None]
    return out


@dataclass(frozen=True, eq=False)
class BodySizeState:
    """The streaming state: the feature names, the sums of the measurements so far and their count."""

    params: BodySizeParams
    names: tuple[str, ...]
    pitch: float
    n: int = 0
    total: tuple = (0.0, 0.0, 0.0, 0.0, 0.0)

    @property
    def size(self) -> BodySize | None:
        """The size measured so far (None before the first two-footed frame)."""
        return None if self.n == 0 else _size(np.asarray(self.total) / self.n, self.n)


def initial_state(names: Sequence[str], pitch: float, params: BodySizeParams | None = None) -> BodySizeState:
    """The state before a take's first frame; ``names`` are the vector's columns (``FeatureParams.vector_names``)."""
    return BodySizeState(params or BodySizeParams(), tuple(names), float(pitch))


def _factor_rows(sizes: list[BodySize | None], p: BodySizeParams) -> np.ndarray:
    out = np.empty((len(sizes), 3))
    for t, s in enumerate(sizes):
        f = size_factors(s if s is not None else p.reference, p)
        out[t] = f["x"], f["z"], f["area"]
    return out


def step(state: BodySizeState, frame: FrameFeatures) -> tuple[BodySizeState, np.ndarray]:
    """Normalize one frame's vector; the first two-footed frames also measure the size."""
    p = state.params
    x = np.asarray(frame.vector, dtype=float)
    if p.mode == "none":
        return state, x.copy()
    vals, ok = frame_sizes(np.asarray(frame.labels)[None], np.asarray(frame.foot_force)[None], state.pitch,
                           p.min_foot_sensels)
    if ok[0] and state.n < p.calibration_frames:
        state = replace(state, n=state.n + 1, total=tuple(float(a + b) for a, b in zip(state.total, vals[0])))
    fx, fz, fa = _factor_rows([state.size], p)[0]
    return state, _apply(x, state.names, fx, fz, fa)


def normalize_size(fs: FeatureSet, params: BodySizeParams | None = None) -> np.ndarray:
    """Batch path: ``fs.vector`` normalized by the size measured on the take itself (as :func:`step` frame by frame)."""
    p = params or BodySizeParams()
    X = np.asarray(fs.vector, dtype=float)
    if p.mode == "none" or len(X) == 0:
        return X.copy()
    vals, ok = frame_sizes(fs.labels, fs.foot_force, fs.spec.pitch, p.min_foot_sensels)
    use = ok & (np.cumsum(ok) <= p.calibration_frames)
    cum = np.cumsum(np.where(use[:, None], vals, 0.0), axis=0)
    count = np.cumsum(use)
    sizes = [None if count[t] == 0 else _size(cum[t] / count[t], int(count[t])) for t in range(len(X))]
    F = _factor_rows(sizes, p)
    return _apply(X, fs.params.vector_names, F[:, 0], F[:, 1], F[:, 2])


def size_features(fs: FeatureSet, params: BodySizeParams | None = None) -> FeatureSet:
    """The feature set with its vector size-normalized (:func:`normalize_size`); everything else kept."""
    return replace(fs, vector=normalize_size(fs, params))
