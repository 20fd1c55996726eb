"""The parameters of the per-frame features (§4.2) and the names of the feature vector's columns.

:class:`FeatureParams` holds every setting of the segmentation, the left/right
rule, the Hu image and its scaling, the ankle estimate and the two groups of
features beyond the paper; ``docs/features.md`` describes what each one does.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from ..errors import ValidationError
from ..pressure import PadSpec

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
]

#: Names of the paper's 10 features per frame, in vector order (§4.2).
VECTOR_NAMES = ("cop_vx", "cop_vz", "area_left", "area_right", "hu1", "hu2", "hu3", "hu4", "hu5", "hu6")
#: Names of the two load features appended when ``FeatureParams.load_features`` (beyond the paper).
LOAD_NAMES = ("load_share_left", "load_total")
#: Names of the two COP-offset features appended when ``FeatureParams.offset_features`` (beyond the paper).
OFFSET_NAMES = ("cop_offset_x", "cop_offset_z")
#: At most this many seeds are tried per frame before giving up on finding two feet.
MAX_SEEDS = 8
#: The images the Hu moments can be computed on (``FeatureParams.hu_source``).
HU_SOURCES = ("relative", "pressure", "contact")
#: How Hu 1..6 enter the vector (``FeatureParams.hu_scaling``).
HU_SCALINGS = ("signed-log", "raw")
#: Foot segmentations (``FeatureParams.segmentation``): the box rule then the nearer-foot split, or the box rule alone.
SEGMENTATIONS = ("nearest", "box")
#: Left/right rules (``FeatureParams.left_right``).
LEFT_RIGHT_RULES = ("continuity", "facing")
#: At most this many rounds of the nearer-foot split (step 6 of the segmentation).
MAX_SPLIT_ITERATIONS = 10
#: Default ``eps`` of the signed log per Hu source (see FeatureParams.hu_log_eps).
DEFAULT_LOG_EPS = MappingProxyType({"relative": 1e-2, "contact": 1e-2, "pressure": 1e-7})

#: Foot labels in a label image: 0 is no foot (or noise).
LEFT, RIGHT = 1, 2


def round_half_up(x):
    """Round to the nearest integer, halves upwards (shift-consistent, unlike banker's rounding).

    >>> round_half_up([0.5, 1.5, -0.5, 2.49]).tolist()
    [1.0, 2.0, 0.0, 2.0]
    """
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
        feet the Hu moments are computed on (``docs/features.md``).
    hu_scaling
        ``"signed-log"`` or ``"raw"``: how Hu 1..6 enter the vector.
    hu_log_eps
        ``eps`` of the signed log ``sign(h) * log10(1 + |h| / eps)``; None
        picks :data:`DEFAULT_LOG_EPS` for ``hu_source``: 1e-2 for the unit-free
        sources (their Hu 1 is of order 0.3-3), 1e-7 for raw levels (Hu 1..6
        about 1e-2 .. 1e-20 on the paper's pad).
    ankle_rows
        How many rear-most rows of a foot give the ankle estimate (paper: 3).
    segmentation
        ``"nearest"`` (default): the paper's box rule, then the two feet's
        sensels re-split by the nearer foot under a foot-shaped metric, which
        separates touching feet. ``"box"``: the box rule alone.
    left_right
        ``"continuity"`` (default): feet that stay down keep their labels,
        also through a cross-over step; ``"facing"``: the paper's rule, the
        foot with the smaller mean column is left.
    load_features
        ``True`` (default, beyond the paper): append the two load features
        ``[load_share_left, load_total]`` (:data:`LOAD_NAMES`) to the paper's
        10-vector; ``False``: the paper's 10-vector exactly.
    load_calibration_frames
        The user's standing load -- the reference of ``load_total`` -- is the
        mean total force of the first this many loaded frames (default 12:
        the first second of quiet standing every session starts with, §4.1).
    offset_features
        ``True`` (default, beyond the paper): append the two COP-offset
        features ``[cop_offset_x, cop_offset_z]`` (:data:`OFFSET_NAMES`) after
        the load features; ``False``: leave them out.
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
        Default 0.13 m (one box width, 10 sensels on the paper's pad).

    Examples
    --------
    >>> p = FeatureParams()
    >>> p.n_features, p.box_cells(PadSpec())
    (14, (24, 10))
    >>> FeatureParams(load_features=False, offset_features=False).vector_names == VECTOR_NAMES
    True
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
        h = max(1, int(round_half_up(self.box_length / spec.pitch)))
        w = max(1, int(round_half_up(self.box_width / spec.pitch)))
        return h, w

    def with_(self, **changes) -> "FeatureParams":
        """A copy with some fields changed (:func:`dataclasses.replace`)."""
        return replace(self, **changes)

    @classmethod
    def paper(cls) -> "FeatureParams":
        """The paper's features (§4.2): the box rule for the feet, left and right by the facing
        direction, the 10-vector (no load or COP-offset features), Hu 1-6 of the pressure image as they are."""
        return cls(segmentation="box", left_right="facing", load_features=False, offset_features=False,
                   hu_source="pressure", hu_scaling="raw")
