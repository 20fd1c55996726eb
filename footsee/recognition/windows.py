"""Windows, eq. 2 and the database templates of the onset search (§5).

The user's window ``X_i = (x_{i-l} ... x_{i+k})`` (:func:`feature_window`) is
compared with the database windows at the onsets of all actions
(:func:`onset_templates`) and with the quiet-standing pseudo-template
(:func:`quiet_template`) by ``D = sum_j w_j d(x_{i+j}, x'_{i'+j})`` (eq. 2,
:func:`window_distance`, the hat :func:`hat_weights`). Beyond the paper: the
templates' tempo variants (:func:`tempo_variant`). :func:`cop_direction` is a
window's mean COP velocity direction (the COP pre-filter's).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from ..errors import ValidationError
from ..matchers import inverse_variance
from .activity import QuietModel, activity_score, mahalanobis_sq
from .params import OnsetParams, RecognitionParams
from .takes import LabelledFeatures, interp_rows

__all__ = ["OnsetTemplate", "hat_weights", "feature_windows", "feature_window", "window_distance",
           "quiet_template", "onset_frame", "onset_templates", "tempo_variant", "cop_direction"]


# ---------------------------------------------------------------------------------------
# windows and eq. 2
# ---------------------------------------------------------------------------------------
def hat_weights(look_back: int = 6, look_ahead: int = 10) -> np.ndarray:
    """Linear hat weights centred on ``j = 0`` for ``j = -l..k``, summing to 1 (eq. 2).

    ``w_j = 1 - |j| / (max(l, k) + 1)``, then normalized.

    >>> w = hat_weights(1, 1); [round(float(v), 3) for v in w]
    [0.25, 0.5, 0.25]
    """
    l, k = int(look_back), int(look_ahead)
    if l < 0 or k < 0:
        raise ValidationError(f"look_back and look_ahead must be >= 0, got {l}, {k}")
    j = np.arange(-l, k + 1)
    w = 1.0 - np.abs(j) / (max(l, k) + 1)
    return w / w.sum()


def feature_windows(features, centers, look_back: int = 6, look_ahead: int = 10) -> np.ndarray:
    """Windows ``X_i = (x_{i-l} .. x_{i+k})`` for every ``i`` in ``centers``: (n, l+k+1, D).

    Frames outside the take repeat the edge frame (frame 0 before the start,
    the last frame after the end) -- the same rule the streaming recognizer
    uses at the start of a stream and :func:`~footsee.recognition.stream.finish` at its end.
    """
    x = np.asarray(features, dtype=float)
    c = np.asarray(centers, dtype=int).reshape(-1)
    idx = c[:, None] + np.arange(-look_back, look_ahead + 1)[None, :]
    return x[np.clip(idx, 0, x.shape[0] - 1)]


def feature_window(features, i: int, look_back: int = 6, look_ahead: int = 10) -> np.ndarray:
    """The window ``X_i`` around frame ``i``, shape (l+k+1, D) (§5; edges repeated)."""
    return feature_windows(features, [i], look_back, look_ahead)[0]


def window_distance(a, b, variance, weights) -> np.ndarray:
    """``D(X, X') = sum_j w_j d(x_j, x'_j)`` (eq. 2); broadcasts over leading axes."""
    return mahalanobis_sq(a, b, variance) @ np.asarray(weights, dtype=float)


def quiet_template(mean, look_back: int = 6, look_ahead: int = 10) -> np.ndarray:
    """The quiet-standing pseudo-template: ``mu`` repeated ``l + k + 1`` times (§5)."""
    mu = np.asarray(mean, dtype=float).reshape(1, -1)
    return np.repeat(mu, look_back + look_ahead + 1, axis=0)


# ---------------------------------------------------------------------------------------
# templates
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False, kw_only=True)
class OnsetTemplate:
    """A database action's onset window (§5).

    ``onset`` is the take pad frame aligned with the window's ``j = 0``;
    ``segment_start``/``segment_end`` the segment's pad range ``[start, end)``.
    """

    label: str
    take_id: str
    take_index: int
    segment_index: int
    onset: int
    segment_start: int
    segment_end: int
    window: np.ndarray


def onset_frame(activity: np.ndarray, start: int, end: int, threshold: float) -> int:
    """First frame in ``[start, end)`` whose activity exceeds ``threshold``; ``start`` if none."""
    above = np.flatnonzero(np.asarray(activity[start:end]) > threshold)
    return int(start + above[0]) if above.size else int(start)


def _onset_params(params: RecognitionParams | OnsetParams) -> OnsetParams:
    return params.onset if isinstance(params, RecognitionParams) else params


def onset_templates(database: Sequence[LabelledFeatures], quiet: QuietModel,
                    params: RecognitionParams | OnsetParams = OnsetParams()) -> tuple[OnsetTemplate, ...]:
    """One onset window per labelled database action (§5).

    The onset is the first frame of the segment whose activity exceeds the
    quiet threshold (the segment start when none does); the window around it
    is cut from the take's features with the edge rule of :func:`feature_windows`.
    """
    p = _onset_params(params)
    out = []
    for ti, t in enumerate(database):
        act = activity_score(t.features, quiet)
        for si, s in enumerate(t.segments):
            if s.is_quiet:
                continue
            a, b = t.pad_range(s)
            on = onset_frame(act, a, b, quiet.threshold)
            win = feature_window(t.features, on, p.look_back, p.look_ahead)
            win.setflags(write=False)
            out.append(OnsetTemplate(label=s.label, take_id=t.take_id, take_index=ti, segment_index=si, onset=on,
                                     segment_start=a, segment_end=b, window=win))
    return tuple(out)


def _scaled_index(v: int, rate: float) -> int:
    return int(np.floor(v / rate + 0.5))


def tempo_variant(take: LabelledFeatures, rate: float, velocity_dims: Sequence[int] = (0, 1)) -> LabelledFeatures:
    """The take as performed ``rate`` times as fast: frame ``i`` is the take at ``i * rate`` (beyond the paper).

    Features are linearly interpolated at ``i * rate`` (``i = 0 ..
    floor((T - 1) / rate)``), the velocity columns ``velocity_dims`` (the COP
    velocity) multiplied by ``rate``; segment bounds (both clocks) are divided
    by ``rate`` and rounded (half up), at least one frame long. The other
    features are kept as they are. ``OnsetParams.tempo_variants`` adds such
    copies of every database take as templates; the take id is
    ``"<id>@x<rate>"``.

    >>> t = LabelledFeatures("a", np.arange(5.0)[:, None] * [1.0, 1.0, 2.0])
    >>> tempo_variant(t, 2.0).features.tolist()
    [[0.0, 0.0, 0.0], [4.0, 4.0, 4.0], [8.0, 8.0, 8.0]]
    """
    r = float(rate)
    if not (np.isfinite(r) and r > 0):
        raise ValidationError(f"tempo_variant: rate must be a positive number, got {rate!r}")
    x = take.features
    T = x.shape[0]
    q = np.arange(int(np.floor((T - 1) / r + 1e-9)) + 1) * r
    y = interp_rows(x, q)
    dims = list(velocity_dims)
    y[:, dims] *= r
    Tn = y.shape[0]
    segs = []
    for sg in take.segments:
        ps = min(_scaled_index(sg.pad_start, r), Tn - 1)
        pe = max(ps + 1, _scaled_index(sg.pad_end, r))
        ms = _scaled_index(sg.start, r)
        me = max(ms + 1, _scaled_index(sg.end, r))
        segs.append(replace(sg, start=ms, end=me, pad_start=ps, pad_end=pe))
    return LabelledFeatures(f"{take.take_id}@x{r:g}", y, tuple(segs))


def cop_direction(windows: np.ndarray, variance: np.ndarray, weights: np.ndarray, dims) -> np.ndarray:
    """Hat-weighted mean of the whitened COP velocity of windows (..., L, D) -> (..., 2)."""
    scale = np.sqrt(inverse_variance(variance))[list(dims)]
    v = windows[..., list(dims)] * scale
    return np.einsum("...ld,l->...d", v, weights)
