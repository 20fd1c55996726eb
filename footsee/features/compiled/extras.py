"""The sequential columns of the feature vector, compiled: COP velocity (§4.2) and, beyond the paper,
the load features and the COP offsets (``docs/features.md``, "Load" and "COP offset").

Each is a scalar recurrence over frames carried in the state array (:mod:`.layout`),
the same one :mod:`footsee.features.reference.measures` runs, so a batch and a
stream give the same doubles.
"""

from __future__ import annotations

from ._jit import jit
from .layout import (F_ALPHA, F_RATE, S_HAS_OFFSET_HELD, S_HAS_OFFSET_REF, S_HAS_PREV_COP, S_LOAD_N, S_LOAD_TOTAL,
                     S_OFFSET_HELD, S_OFFSET_REF, S_PREV_COP)


@jit
def cop_velocity(cop, valid, cf, state, out):
    """Finite-difference COP velocity (m/s) into ``out`` (2,); 0 unless this and the previous frame have contact.
    Then the previous COP becomes this frame's."""
    if valid and state[S_HAS_PREV_COP] != 0.0:
        out[0] = (cop[0] - state[S_PREV_COP]) * cf[F_RATE]
        out[1] = (cop[1] - state[S_PREV_COP + 1]) * cf[F_RATE]
    else:
        out[0], out[1] = 0.0, 0.0
    state[S_PREV_COP], state[S_PREV_COP + 1] = cop[0], cop[1]
    state[S_HAS_PREV_COP] = 1.0 if valid else 0.0


@jit
def load_features(force, n_cal, state, out):
    """``[load_share_left, load_total]`` into ``out`` (2,).

    The share is F_left / (F_left + F_right), 0.5 on an empty pad; the total
    is relative to the running mean total force of the first ``n_cal`` loaded
    frames (this frame included), 0 on an empty pad or before any contact.
    """
    tot = force[0] + force[1]
    loaded = tot > 0
    out[0] = force[0] / tot if loaded else 0.5
    count = state[S_LOAD_N] + (1.0 if loaded else 0.0)  # the count saturates at n_cal: nothing is added past it
    use = loaded and count <= n_cal
    total = state[S_LOAD_TOTAL] + (tot if use else 0.0)
    n_used = min(count, float(n_cal))
    ref = total / max(n_used, 1.0) if n_used > 0 else 0.0
    out[1] = tot / ref if ref > 0 else 0.0
    state[S_LOAD_TOTAL], state[S_LOAD_N] = total, n_used


@jit
def cop_offsets(cop, valid, cf, state, out):
    """``[cop_offset_x, cop_offset_z]`` into ``out`` (2,): the COP minus an exponential mean of it over the
    loaded frames (weight F_ALPHA); without contact the last loaded COP against the reference; 0 before any."""
    if valid:
        hx, hz = cop[0], cop[1]
        state[S_OFFSET_HELD], state[S_OFFSET_HELD + 1], state[S_HAS_OFFSET_HELD] = hx, hz, 1.0
        if state[S_HAS_OFFSET_REF] == 0.0:
            state[S_OFFSET_REF], state[S_OFFSET_REF + 1], state[S_HAS_OFFSET_REF] = hx, hz, 1.0
        rx, rz = state[S_OFFSET_REF], state[S_OFFSET_REF + 1]
        out[0], out[1] = hx - rx, hz - rz
        alpha = cf[F_ALPHA]
        state[S_OFFSET_REF], state[S_OFFSET_REF + 1] = rx + alpha * (hx - rx), rz + alpha * (hz - rz)
    elif state[S_HAS_OFFSET_HELD] != 0.0:
        out[0] = state[S_OFFSET_HELD] - state[S_OFFSET_REF]
        out[1] = state[S_OFFSET_HELD + 1] - state[S_OFFSET_REF + 1]
    else:
        out[0], out[1] = 0.0, 0.0
