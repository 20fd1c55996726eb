"""The onset search (§5): which database action starts, or quiet standing, when activity rises.

Above the activity threshold the user's window is compared with the onset
templates and the quiet template (eq. 2, :func:`search_onset`); a label stage
(:mod:`footsee.recognition.label`) chooses the label. Beyond the paper: the
aligned search (:func:`search_aligned`: the windows a few frames around the
onset) and deferral while the footwork does not yet tell the labels apart
(:class:`~footsee.recognition.params.OnsetParams`), and the COP pre-filter
(:func:`cop_prefilter`). :func:`onset_step` is the recognizer's decision
while no action plays.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np

from ..labels import QUIET
from .events import Event
from .label import LabelDecision, LabelQuery, resolve_template
from .model import RecognitionModel
from .monitor import new_playback, start_event
from .params import RecognitionParams
from .state import RecognizerState
from .windows import cop_direction

__all__ = ["cop_prefilter", "search_onset", "search_aligned", "onset_step"]


def cop_prefilter(model: RecognitionModel, params: RecognitionParams, win: np.ndarray, d: np.ndarray) -> None:
    """The COP pre-filter (``LabelParams.cop_prefilter``): sets excluded templates' ``d`` to ``inf`` in place.

    A template is excluded when both its and the user's hat-weighted mean COP
    velocity (whitened) are at least ``cop_min_speed`` long and their cosine is
    below ``cop_min_cos``. The quiet template is always kept.
    """
    if not params.cop_prefilter:
        return
    u = cop_direction(win, model.variance, model.weights, params.cop_dims)
    un = float(np.linalg.norm(u))
    tn = np.linalg.norm(model.template_cop, axis=1)
    if un >= params.cop_min_speed:
        cos = (model.template_cop @ u) / np.maximum(tn * un, 1e-300)
        excluded = (tn >= params.cop_min_speed) & (cos < params.cop_min_cos)
        d[:-1][excluded] = np.inf


# ---------------------------------------------------------------------------------------
# the onset search
# ---------------------------------------------------------------------------------------
def _label(state: RecognizerState, i: int, trigger: int, win: np.ndarray, d: np.ndarray) -> LabelDecision:
    m, p = state.model, state.params
    cop_prefilter(m, p, win, d)
    query = LabelQuery(params=p, labels=m.candidate_labels, groups=m.template_groups, group_labels=m.group_labels,
                       window=win, distances=d, trigger=trigger, frame=i,
                       growing=state.frames_between(max(trigger - p.look_back, state.first_buffered), i + p.look_ahead))
    return m.label_stage.choose(query)


def search_onset(state: RecognizerState, i: int, trigger: int) -> tuple[LabelDecision, int, np.ndarray]:
    """The paper's onset search (§5): the user's window at ``i`` against the onset templates and quiet.

    Returns the label stage's decision, the template to play (``len(templates)``
    = quiet) and the matched take frame of every template (its onset).
    """
    m = state.model
    win, _ = state.window(i)
    d = m.matcher.distances(win).astype(float, copy=True)
    dec = _label(state, i, trigger, win, d)
    return dec, resolve_template(m.candidate_labels, d, dec.label), m.template_onsets


@lru_cache(maxsize=32)
def _shift_order(lo: int, hi: int) -> np.ndarray:
    """``lo..hi`` ordered by ``|delta|`` (0, -1, 1, -2, 2, ...): argmin ties go to the smallest shift."""
    d = np.array(sorted(range(lo, hi + 1), key=lambda v: (abs(v), v)), dtype=int)
    d.setflags(write=False)
    return d


def search_aligned(state: RecognizerState, i: int, trigger: int) -> tuple[LabelDecision, int, np.ndarray]:
    """Onset search with alignment tolerance, ``i - trigger`` frames after the trigger (beyond the paper).

    The user's window at ``i`` against each action's windows at
    ``onset + (i - trigger) + delta`` (``delta`` in ``onset_shifts``, clipped
    to the segment; ``model.offset_matchers`` or ``model.position_matcher``)
    and the quiet template; the best per template counts (ties: the smallest
    ``|delta|``). Returns as :func:`search_onset`, the matched take frame of
    every template being its best position.
    """
    m, p = state.model, state.params
    win, _ = state.window(i)
    sp = m.template_spans
    offsets = (i - trigger) + _shift_order(*p.onset_shifts)
    pos = np.clip(sp[:, 1, None] + offsets[None, :], sp[:, 2, None], sp[:, 3, None] - 1)
    lo, hi = m.offset_range
    if m.offset_matchers and lo <= offsets.min() and offsets.max() <= hi:
        # fast path: only the windows at these offsets (one small matcher per offset)
        cols = [m.offset_matchers[o - lo].distances(win) for o in offsets]
        dd = np.stack([c[:-1] for c in cols], axis=1)
        d_quiet = cols[0][-1]
    else:  # runtime settings beyond the model's offsets: every segment window
        d_all = m.position_matcher.distances(win)
        dd = d_all[sp[:, 0, None] + pos - sp[:, 2, None]]
        d_quiet = d_all[-1]
    j = np.argmin(dd, axis=1)
    rows = np.arange(sp.shape[0])
    d = np.append(dd[rows, j], d_quiet).astype(float)
    dec = _label(state, i, trigger, win, d)
    return dec, resolve_template(m.candidate_labels, d, dec.label), pos[rows, j]


def onset_step(state: RecognizerState, i: int, s_i: float) -> tuple[RecognizerState, tuple[Event, ...]]:
    """The decision about frame ``i`` while no action plays: wait, reject, defer or start (§5).

    Above the activity threshold (or with a deferred trigger pending) the onset
    search runs; the quiet template rejects, a weak margin waits
    (``OnsetParams.max_defer``), otherwise the chosen template starts.
    """
    m, p = state.model, state.params
    if state.pending is None:
        if state.cooldown > 0:
            return replace(state, cooldown=state.cooldown - 1), ()
        if s_i <= m.quiet.threshold:
            return state, ()
    trigger = i if state.pending is None else state.pending
    if not p.aligned_search:  # the paper's search: the onset windows only, commit at once
        dec, best, positions = search_onset(state, i, trigger)
        wait = False
    else:  # alignment tolerance; a weak margin may wait
        dec, best, positions = search_aligned(state, i, trigger)
        wait = p.defers and i - trigger < p.max_defer and dec.confidence < p.commit_ratio
    ru = (dec.runner_up, dec.runner_up_score)
    if dec.label == QUIET:
        _, base = state.window(i)
        s_u = float(base @ m.weights)  # the user's own S_i: D to the quiet template under eq. 2
        nd = dec.score / s_u if s_u > 0 else 0.0
        ev = Event(frame=i, kind="rejected", label=QUIET, take_id=None, take_frame=None, warp_rate=1.0,
                   distance=dec.score, normalized=nd, activity=s_i, decided_at=state.n - 1,
                   runner_up=ru[0], runner_up_distance=ru[1])
        return replace(state, cooldown=p.refractory_frames, pending=None), (ev,)
    if wait:  # ambiguous: let the footwork tell
        return replace(state, pending=trigger), ()
    new = new_playback(m, best, float(positions[best]), trigger)
    state = replace(state, play=new, pending=None)
    return state, (start_event(state, i, "start", new, dec.score, s_i, ru),)
