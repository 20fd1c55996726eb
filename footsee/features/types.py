"""The data types of the per-frame features: the streaming state, one frame's features, a stack of them (§4.2)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ValidationError
from ..pressure import PadSpec
from .params import FeatureParams

__all__ = ["FeatureState", "FrameFeatures", "FeatureSet"]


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


def label_memory(labels: np.ndarray, params: FeatureParams) -> bytes | None:
    """What :attr:`FeatureState.prev_labels` keeps of a frame's labels: their bytes under the
    ``"continuity"`` rule when the frame has a foot, else None."""
    if params.left_right != "continuity" or not labels.any():
        return None
    return np.ascontiguousarray(labels, dtype=np.int8).tobytes()


def frozen(a: np.ndarray) -> np.ndarray:
    """``a`` as a C-contiguous read-only array (a copy only where ``a`` is not contiguous)."""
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


ARRAY_FIELDS = ("vector", "cop", "cop_valid", "labels", "foot_present", "foot_cop", "areas", "foot_force",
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
            object.__setattr__(self, name, frozen(a))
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
        return FrameFeatures(**{n: (bool(getattr(self, n)[i]) if n == "cop_valid" else frozen(getattr(self, n)[i].copy()))
                                for n in ARRAY_FIELDS})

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
            kw = {n: np.stack([np.asarray(getattr(f, n)) for f in frames]) for n in ARRAY_FIELDS}
        return cls(**kw, spec=spec, params=params)
