"""Between the Python types and the compiled kernel: settings, state and results as the kernel's arrays.

:func:`config` turns a ``(PadSpec, FeatureParams)`` into the kernel's settings
(:mod:`.compiled.layout`), computed with the reference's own Python
expressions so that every threshold is the same double; :func:`run` converts
a :class:`~footsee.features.FeatureState` to the kernel's state array, calls
the kernel over a stack of frames, scales the Hu moments with
:func:`~footsee.features.scale_hu` (numpy's ``log10``, as the reference) and
converts the state back; :func:`fields` gives the
:class:`~footsee.features.FeatureSet` / :class:`~footsee.features.FrameFeatures`
fields as views of the kernel's outputs.
"""

from __future__ import annotations

import functools
import threading

import numpy as np

from ..pressure import PadSpec
from .compiled import layout as L
from .params import FeatureParams
from .types import FeatureState, FrameFeatures

__all__ = ["Config", "config", "run", "fields", "frame_features"]

_HU_SOURCES = {"relative": L.HU_RELATIVE, "pressure": L.HU_PRESSURE, "contact": L.HU_CONTACT}


class Config:
    """The kernel's settings for one pad and parameter set (read-only arrays ``ci``, ``cf``) and what the
    Python side needs around it: vector length ``nf``, Hu scaling and its ``eps``, the work buffer's size."""

    __slots__ = ("ci", "cf", "nf", "signed_log", "work_bytes")

    def __init__(self, spec: PadSpec, params: FeatureParams, work_size):
        H, W = params.box_cells(spec)
        ci = np.zeros(L.N_INT, dtype=np.int64)
        ci[L.I_CONTACT] = int(params.contact_level)
        ci[L.I_MIN_SENSELS] = int(params.min_foot_sensels)
        ci[L.I_CONNECTIVITY] = int(params.connectivity)
        ci[L.I_BOX_H], ci[L.I_BOX_W] = H, W
        ci[L.I_ANKLE_ROWS] = int(params.ankle_rows)
        ci[L.I_NEAREST] = params.segmentation == "nearest"
        ci[L.I_CONTINUITY] = params.left_right == "continuity"
        ci[L.I_HU_SOURCE] = _HU_SOURCES[params.hu_source]
        ci[L.I_LOAD] = bool(params.load_features)
        ci[L.I_LOAD_FRAMES] = int(params.load_calibration_frames)
        ci[L.I_OFFSET] = bool(params.offset_features)
        ci[L.I_SIGNED_LOG] = params.hu_scaling == "signed-log"
        cf = np.zeros(L.N_FLOAT)
        cf[L.F_PITCH], cf[L.F_X0], cf[L.F_Z0] = spec.pitch, spec.x0, spec.z0
        cf[L.F_HALF_ROWS], cf[L.F_HALF_COLS] = (spec.rows - 1) / 2.0, (spec.cols - 1) / 2.0
        cf[L.F_SENSEL_AREA] = spec.sensel_area
        cf[L.F_NEWTON] = spec.kpa_per_level * 1000.0 * spec.sensel_area
        cf[L.F_RATE] = float(spec.rate)
        cf[L.F_FULL_ROWS] = params.full_contact_fraction * H
        cf[L.F_MAX_CROSS] = params.max_cross_width
        cf[L.F_ALPHA] = min(1.0 / (float(params.offset_time) * float(spec.rate)), 1.0)
        cf[L.F_FIT_H], cf[L.F_FIT_W] = H * H / 12.0, W * W / 12.0
        cf[L.F_TWO] = 2.0
        cf[L.F_LOG_EPS] = params.log_eps
        ci.setflags(write=False)
        cf.setflags(write=False)
        self.ci, self.cf = ci, cf
        self.nf = params.n_features
        self.signed_log = params.hu_scaling == "signed-log"
        self.work_bytes = work_size(spec.rows, spec.cols, H, W)


@functools.lru_cache(maxsize=64)
def _config_by_value(spec: PadSpec, params: FeatureParams, work_size) -> Config:
    return Config(spec, params, work_size)


_BY_ID: dict = {}


def config(spec: PadSpec, params: FeatureParams, work_size) -> Config:
    """The :class:`Config` of a pad and parameters (cached; a stream's state keeps the same two objects,
    so they are first looked up by identity)."""
    hit = _BY_ID.get((id(spec), id(params)))
    if hit is not None and hit[0] is spec and hit[1] is params:
        return hit[2]
    cfg = _config_by_value(spec, params, work_size)
    if len(_BY_ID) > 256:
        _BY_ID.clear()
    _BY_ID[(id(spec), id(params))] = (spec, params, cfg)
    return cfg


def state_array(state: FeatureState) -> np.ndarray:
    """The kernel's state array (:mod:`.compiled.layout`, ``S_*``) of a FeatureState."""
    pair, cop, ref, held = state.last_pair, state.prev_cop, state.offset_ref, state.offset_held
    (lr, lc), (rr, rc) = pair if pair is not None else ((0.0, 0.0), (0.0, 0.0))
    cx, cz = cop if cop is not None else (0.0, 0.0)
    rx, rz = ref if ref is not None else (0.0, 0.0)
    hx, hz = held if held is not None else (0.0, 0.0)
    return np.array([lr, lc, rr, rc, pair is not None, cx, cz, cop is not None, state.load_ref_total,
                     state.load_ref_n, rx, rz, ref is not None, hx, hz, held is not None,
                     state.prev_labels is not None], dtype=np.float64)


def next_state(state: FeatureState, s: np.ndarray, T: int, last_labels: np.ndarray | None) -> FeatureState:
    """The FeatureState after T frames, from the state array ``s`` the kernel left."""
    v = s.tolist()
    memory = state.prev_labels
    if T:
        memory = last_labels.tobytes() if v[L.S_HAS_PREV_LABELS] else None
    return FeatureState(state.spec, state.params,
                        last_pair=((v[0], v[1]), (v[2], v[3])) if v[L.S_HAS_PAIR] else None,
                        prev_cop=(v[5], v[6]) if v[L.S_HAS_PREV_COP] else None,
                        n_frames=state.n_frames + T, prev_labels=memory, load_ref_total=v[L.S_LOAD_TOTAL],
                        load_ref_n=int(v[L.S_LOAD_N]),
                        offset_ref=(v[10], v[11]) if v[L.S_HAS_OFFSET_REF] else None,
                        offset_held=(v[13], v[14]) if v[L.S_HAS_OFFSET_HELD] else None)


_WORK = threading.local()


def work_buffer(nbytes: int) -> np.ndarray:
    """This thread's work buffer for the kernel, reused between calls (it carries nothing between them)."""
    buf = getattr(_WORK, "buf", None)
    if buf is None or buf.size < nbytes:
        buf = _WORK.buf = np.zeros(nbytes, np.uint8)
    return buf


def run(kernel, state: FeatureState, levels: np.ndarray):
    """The kernel module's ``run`` over checked uint8 frames (T, R, C) from ``state``.

    Returns the next state, the labels (T, R, C) and the float and bool output
    matrices (:mod:`.compiled.layout`), the scaled Hu moments in the vector:
    the kernel leaves the signed log's ``1 + |h| / eps`` and ``sign(h)``, and
    numpy's ``log10`` (the reference's) finishes it.
    """
    cfg = config(state.spec, state.params, kernel.work_size)
    T, R, C = levels.shape
    s = state_array(state)
    labels = np.zeros((T + 1, R, C), np.int8)
    if state.prev_labels is not None:
        labels[0].reshape(-1)[:] = np.frombuffer(state.prev_labels, dtype=np.int8)
    f = np.empty((T, cfg.nf + L.O_TAIL))
    b = np.empty((T, L.B_WIDTH), np.bool_)
    kernel.run(levels if levels.flags.c_contiguous else np.ascontiguousarray(levels), cfg.ci, cfg.cf, s,
               work_buffer(cfg.work_bytes), labels, f, b)
    if cfg.signed_log:  # on a contiguous copy, as the reference's scale_hu applies it
        hu = f[:, 4:10].copy()
        np.log10(hu, out=hu)
        np.multiply(f[:, cfg.nf + L.O_HU_SIGN:cfg.nf + L.O_HU_SIGN + 6], hu, out=hu)
        f[:, 4:10] = hu
    return next_state(state, s, T, labels[-1]), labels[1:], f, b


def fields(labels: np.ndarray, f: np.ndarray, b: np.ndarray, nf: int) -> dict:
    """The FeatureSet fields (``labels`` (T, R, C), ``f``, ``b`` of :func:`run`) or, given one frame's
    ``labels[t]``, ``f[t]``, ``b[t]``, the FrameFeatures fields, as views (or copies) of the outputs."""
    lead, t = f.shape[:-1], nf

    def part(at, n, shape=()):
        v = f[..., t + at:t + at + n]
        return v.reshape(lead + shape) if shape else v
    return dict(vector=f[..., :nf], cop=part(L.O_COP, 2), cop_valid=b[..., L.B_COP_VALID], labels=labels,
                foot_present=b[..., L.B_PRESENT:L.B_PRESENT + 2], foot_cop=part(L.O_FOOT_COP, 4, (2, 2)),
                areas=part(L.O_AREAS, 2), foot_force=part(L.O_FORCE, 2), ankle=part(L.O_ANKLE, 4, (2, 2)),
                ankle_cell=part(L.O_ANKLE_CELL, 4, (2, 2)), ankle_valid=b[..., L.B_ANKLE_VALID:L.B_ANKLE_VALID + 2],
                hu_raw=part(L.O_HU_RAW, 7))


def frame_features(labels: np.ndarray, f: np.ndarray, b: np.ndarray, nf: int) -> FrameFeatures:
    """One frame's :class:`~footsee.features.FrameFeatures` as views of its rows ``f``, ``b`` and its labels."""
    t = nf
    return FrameFeatures(
        vector=f[:nf], cop=f[t + L.O_COP:t + L.O_COP + 2], cop_valid=bool(b[L.B_COP_VALID]), labels=labels,
        foot_present=b[L.B_PRESENT:L.B_PRESENT + 2], foot_cop=f[t + L.O_FOOT_COP:t + L.O_FOOT_COP + 4].reshape(2, 2),
        areas=f[t + L.O_AREAS:t + L.O_AREAS + 2], foot_force=f[t + L.O_FORCE:t + L.O_FORCE + 2],
        ankle=f[t + L.O_ANKLE:t + L.O_ANKLE + 4].reshape(2, 2),
        ankle_cell=f[t + L.O_ANKLE_CELL:t + L.O_ANKLE_CELL + 4].reshape(2, 2),
        ankle_valid=b[L.B_ANKLE_VALID:L.B_ANKLE_VALID + 2], hu_raw=f[t + L.O_HU_RAW:t + L.O_HU_RAW + 7])
