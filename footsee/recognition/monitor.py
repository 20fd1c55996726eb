"""Monitoring a playing action (§5): ``D / (s_i + s_i')``, timewarp, re-search, end.

While a database action plays, the user's window is compared with the
database at the current alignment (:func:`alignment_distance`); a user faster
or slower than the database gets a new timewarp rate (:func:`warp_fit`), a
mismatch (the normalized distance above ``MonitorParams.mismatch_threshold``
for ``mismatch_frames`` frames) a re-search, and the action ends when its
database segment is over and the user quiet. :func:`monitor_step` is the
recognizer's decision about a frame while an action plays.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np

from .events import Event
from .label import runner_up
from .model import RecognitionModel
from .state import Playback, RecognizerState
from .takes import interp_rows

__all__ = ["alignment_distance", "warp_fit", "new_playback", "start_event", "monitor_step"]


def new_playback(model: RecognitionModel, template: int, pos: float, start: int) -> Playback:
    """Playback of ``template`` from take frame ``pos`` at the recorded tempo."""
    t = model.templates[template]
    return Playback(template, t.take_index, t.label, t.take_id, t.segment_end, float(pos), 1.0, start)


def alignment_distance(state: RecognizerState, i: int, take: int, pos: float, rate: float):
    """Eq. 2 at the alignment (user frame ``i`` <-> take frame ``pos``, ``rate``), ``D / (s_i + s_i')``
    (``MonitorParams.normalizer``) and the database frame's activity ``s_i'``."""
    m, on = state.model, state.params.onset
    win, base = state.window(i)
    j = np.arange(-on.look_back, on.look_ahead + 1)
    rows = interp_rows(m.takes[take].features, pos + rate * j)
    inv = m.inv_variance
    dist = float(np.einsum("ld,ld,d->l", win - rows, win - rows, inv) @ m.weights)
    dq = rows[on.look_back] - m.quiet.mean
    s_db = float(np.dot(dq * dq, m.quiet_inv))
    s_i = state.activity_at(i)
    if state.params.monitor.normalizer == "window":
        dev = rows - m.quiet.mean
        norm = float(base @ m.weights) + float(np.einsum("ld,ld,d->l", dev, dev, inv) @ m.weights)
    else:
        norm = s_i + s_db
    if norm > 0:
        nd = dist / norm
    else:
        nd = 0.0 if dist == 0 else float("inf")
    return dist, nd, s_db


@lru_cache(maxsize=32)
def _warp_grid(rmin: float, rmax: float, steps: int, offsets: float, step_: float):
    rates = np.geomspace(rmin, rmax, steps)
    deltas = np.arange(-offsets, offsets + 0.5 * step_, step_)
    rates.setflags(write=False)
    deltas.setflags(write=False)
    return rates, deltas


def _warp_costs(x: np.ndarray, user: np.ndarray, inv: np.ndarray, p: float, deltas: np.ndarray, rates: np.ndarray,
                o: np.ndarray) -> np.ndarray:
    """``cost[a, b]``: the mean over the window of eq. 1 between the user and the take at ``p + deltas[a] + rates[b] o``.

    The take's rows are linear between frames (clamped, as
    :func:`~footsee.recognition.takes.interp_rows`): with ``e = x_r - y_u`` and
    ``dx = x_{r+1} - x_r``, a position ``r + f`` costs
    ``e.e + 2 f e.dx + f^2 dx.dx`` (weighted by ``inv``), so the three forms
    are computed once per take row ``r`` the grid reaches and window frame
    ``u`` (a few thousand values) instead of interpolating every candidate
    (``deltas x rates x window x features``, about 100,000 values): 8 times
    faster, equal to 3e-15 relative.
    """
    T = x.shape[0]
    q = np.clip(p + deltas[:, None, None] + rates[None, :, None] * o, 0.0, T - 1.0)
    q0 = np.floor(q).astype(np.intp)
    f = q - q0
    lo, hi = int(q0.min()), int(q0.max())
    rows = x[lo:hi + 1]
    dx = x[np.minimum(np.arange(lo + 1, hi + 2), T - 1)] - rows
    e = rows[:, None, :] - user[None, :, :]
    we = e * inv
    ee = np.einsum("rud,rud->ru", we, e).ravel()
    edx = np.einsum("rud,rd->ru", we, dx).ravel()
    dxdx = (dx * dx) @ inv
    U = o.size
    flat = (q0 - lo) * U + np.arange(U)
    return (ee[flat] + f * (2.0 * edx[flat] + f * dxdx[q0 - lo])).sum(axis=-1) / U


def warp_fit(state: RecognizerState, i: int, play: Playback, offsets: float):
    """Best (delta, rate) over the recent window, its cost and the cost of the current alignment (``WarpParams``)."""
    m, on, w = state.model, state.params.onset, state.params.warp
    first = max(play.start - on.look_back, i - w.warp_window, state.first_buffered)
    last = i + on.look_ahead
    user = state.frames_between(first, last)
    o = np.arange(first, last + 1) - i
    x = m.takes[play.take].features
    inv = m.inv_variance
    rates, deltas = _warp_grid(w.warp_min, w.warp_max, w.warp_steps, offsets, w.warp_offset_step)
    cost = _warp_costs(x, user, inv, play.p, deltas, rates, o)
    a, b = np.unravel_index(int(np.argmin(cost)), cost.shape)
    cur = interp_rows(x, play.p + play.rate * o) - user
    cur_cost = float(np.einsum("ud,ud,d->", cur, cur, inv)) / o.size
    return float(deltas[a]), float(rates[b]), float(cost[a, b]), cur_cost


def _event(state: RecognizerState, i: int, kind: str, play: Playback, dist: float, nd: float, s_i: float,
           ru: tuple[str, float] = ("", float("inf"))) -> Event:
    return Event(frame=i, kind=kind, label=play.label, take_id=play.take_id, take_frame=float(play.p),
                 warp_rate=float(play.rate), distance=float(dist), normalized=float(nd), activity=float(s_i),
                 decided_at=state.n - 1, runner_up=ru[0], runner_up_distance=ru[1])


def start_event(state: RecognizerState, i: int, kind: str, play: Playback, dist: float, s_i: float,
                ru: tuple[str, float] = ("", float("inf"))) -> Event:
    """A search event (``start``, ``research``, ``switch``) for ``play``, its normalized distance at the new alignment."""
    _, nd, _ = alignment_distance(state, i, play.take, play.p, play.rate)
    return _event(state, i, kind, play, dist, nd, s_i, ru)


def _research(state: RecognizerState, i: int, play: Playback, s_i: float, events: list):
    """After a mismatch: the same action re-warped, else a new search (templates and quiet)."""
    m, p = state.model, state.params
    # (a) the same action with a (wider) warp search
    delta, rate, _, _ = warp_fit(state, i, play, p.research_offsets)
    dist2, nd2, _ = alignment_distance(state, i, play.take, play.p + delta, rate)
    if nd2 <= p.mismatch_threshold:
        play = replace(play, p=play.p + delta, rate=rate, mismatch=0, since_warp=0)
        events.append(_event(state, i, "research", play, dist2, nd2, s_i))
        return replace(state, play=play), tuple(events)
    # (b) the research windows (MonitorParams.research_positions) and quiet standing
    win, _ = state.window(i)
    d = m.research_matcher.distances(win)
    best = int(np.argmin(d))
    if best == d.size - 1:
        dist, nd, _ = alignment_distance(state, i, play.take, play.p, play.rate)
        events.append(_event(state, i, "end", play, dist, nd, s_i))
        return replace(state, play=None, cooldown=p.refractory_frames), tuple(events)
    tmpl, pos = (int(v) for v in m.research_index[best])
    ru = runner_up(m.research_labels, d, best)
    if m.template_groups[tmpl] == m.template_groups[play.template]:  # the same action (maybe another tempo)
        t = m.templates[tmpl]
        play = replace(play, template=tmpl, take=t.take_index, take_id=t.take_id, segment_end=t.segment_end,
                       p=float(pos), rate=1.0, mismatch=0, since_warp=0)
        events.append(start_event(state, i, "research", play, float(d[best]), s_i, ru))
        return replace(state, play=play), tuple(events)
    new = new_playback(m, tmpl, pos, i)
    state = replace(state, play=new)
    events.append(start_event(state, i, "switch", new, float(d[best]), s_i, ru))
    return state, tuple(events)


def monitor_step(state: RecognizerState, i: int, s_i: float) -> tuple[RecognizerState, tuple[Event, ...]]:
    """The decision about frame ``i`` while an action plays: advance, end, warp, monitor, re-search (§5)."""
    m, mon, w = state.model, state.params.monitor, state.params.warp
    thr = m.quiet.threshold
    play = state.play
    events: list[Event] = []
    pos = play.p + play.rate
    if pos >= play.segment_end - 1:
        pos = float(play.segment_end - 1)
        if s_i <= thr or play.hold >= mon.end_hold:
            cooldown = state.params.activity.refractory_frames if s_i <= thr else 0
            dist, nd, _ = alignment_distance(state, i, play.take, pos, play.rate)
            ev = Event(frame=i, kind="end", label=play.label, take_id=play.take_id, take_frame=pos,
                       warp_rate=play.rate, distance=dist, normalized=nd, activity=s_i, decided_at=state.n - 1)
            return replace(state, play=None, cooldown=cooldown), (ev,)
        return replace(state, play=replace(play, p=pos, hold=play.hold + 1)), ()
    play = replace(play, p=pos, since_warp=play.since_warp + 1)

    if play.since_warp >= w.warp_interval:
        delta, rate, cost, cur = warp_fit(state, i, play, w.warp_offsets)
        play = replace(play, since_warp=0)
        if cost < (1.0 - w.warp_gain) * cur and abs(rate - play.rate) >= w.warp_min_change * play.rate:
            play = replace(play, p=play.p + delta, rate=rate)
            dist, nd, _ = alignment_distance(state, i, play.take, play.p, play.rate)
            events.append(Event(frame=i, kind="warp", label=play.label, take_id=play.take_id, take_frame=play.p,
                                warp_rate=play.rate, distance=dist, normalized=nd, activity=s_i,
                                decided_at=state.n - 1))

    dist, nd, s_db = alignment_distance(state, i, play.take, play.p, play.rate)
    active = s_i > thr or s_db > thr
    mismatch = play.mismatch + 1 if (active and nd > mon.mismatch_threshold) else 0
    play = replace(play, mismatch=mismatch)
    if mismatch < mon.mismatch_frames:
        return replace(state, play=play), tuple(events)
    return _research(state, i, play, s_i, events)

