"""Smooth tracks through keys, and the clock of one repetition.

A behaviour's plan is piecewise quintic Hermite curves through keys with zero
acceleration (zero velocity too unless a key says otherwise): minimum-jerk
point-to-point profiles (Flash & Hogan, *The coordination of arm
movements*, J. Neurosci. 5, 1985), so joint angular velocities are
continuous. :class:`Clock` turns nominal phase durations into one
repetition's (tempo, speed, jitter); :func:`default_speed` and
:func:`default_amplitude` draw or check a repetition's speed and extent.
"""

from __future__ import annotations

import numpy as np

from ...errors import ValidationError
from ..subject import Subject
from .geometry import SIDES
from .params import CLOCK

__all__ = ["hermite_track", "ramp", "pulse", "Clock", "default_speed", "default_amplitude"]


def hermite_track(t: np.ndarray, times, values, velocities=None) -> np.ndarray:
    """Piecewise quintic Hermite curve through keys with zero acceleration at each key.

    Between two keys with zero velocities this is the minimum-jerk profile
    ``10 s^3 - 15 s^4 + 6 s^5`` (Flash & Hogan 1985). Before the first and
    after the last key the curve holds the end values.

    Parameters
    ----------
    t
        ``(T,)`` sample times.
    times
        ``(K,)`` strictly increasing key times, ``K >= 1``.
    values
        ``(K,)`` or ``(K, D)`` key values.
    velocities
        Same shape as ``values`` (default zeros).

    Returns
    -------
    ndarray, ``(T,)`` or ``(T, D)``

    >>> y = hermite_track(np.array([0.0, 0.5, 1.0]), [0.0, 1.0], [0.0, 1.0])
    >>> [round(float(v), 6) for v in y]
    [0.0, 0.5, 1.0]
    """
    t = np.asarray(t, dtype=float)
    times = np.asarray(times, dtype=float)
    vals = np.asarray(values, dtype=float)
    scalar = vals.ndim == 1
    if scalar:
        vals = vals[:, None]
    vel = np.zeros_like(vals) if velocities is None else np.asarray(velocities, dtype=float).reshape(vals.shape)
    K = times.size
    if K == 0 or vals.shape[0] != K:
        raise ValidationError(f"hermite_track: {K} key times but {vals.shape[0]} key values")
    if K == 1:
        out = np.broadcast_to(vals[0], (t.size, vals.shape[1])).copy()
        return out[:, 0] if scalar else out
    if np.any(np.diff(times) <= 0):
        raise ValidationError(f"hermite_track: key times must increase strictly, got {np.round(times, 4)}")
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, K - 2)
    t0, t1 = times[i], times[i + 1]
    h = t1 - t0
    s = np.clip((t - t0) / h, 0.0, 1.0)
    s2, s3 = s * s, s * s * s
    s4, s5 = s3 * s, s3 * s2
    h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5
    h1 = s - 6 * s3 + 8 * s4 - 3 * s5
    h3 = 10 * s3 - 15 * s4 + 6 * s5
    h4 = -4 * s3 + 7 * s4 - 3 * s5
    out = (h0[:, None] * vals[i] + (h1 * h)[:, None] * vel[i]
           + h3[:, None] * vals[i + 1] + (h4 * h)[:, None] * vel[i + 1])
    return out[:, 0] if scalar else out


def ramp(t, t0, t1):
    """Minimum-jerk step from 0 (t <= t0) to 1 (t >= t1)."""
    return hermite_track(t, [t0, t1], [0.0, 1.0])


def pulse(t, t0, t1, t2, t3):
    """0 -> 1 over [t0, t1], 1 until t2, -> 0 over [t2, t3] (minimum-jerk edges)."""
    return ramp(t, t0, t1) - ramp(t, t2, t3)


class Clock:
    """Phase durations for one repetition: nominal x tempo / speed x jitter (:class:`~.params.ClockParams`)."""

    def __init__(self, subject: Subject, rng: np.random.Generator, speed: float):
        self.s = subject
        self.rng = rng
        self.speed = float(speed)

    def jitter(self, scale: float = 1.0) -> float:
        """A duration factor ``N(1, variability x scale)``, truncated at ``CLOCK.jitter_clip`` SD."""
        v = self.s.variability * scale
        c = CLOCK.jitter_clip
        return float(np.clip(1.0 + v * self.rng.standard_normal(), 1.0 - c * v, 1.0 + c * v))

    def d(self, nominal: float) -> float:
        """One phase's duration (s) from its nominal duration."""
        return nominal * self.s.tempo / self.speed * self.jitter()

    def lead(self) -> float:
        """The neutral lead-in (or lead-out) of a behaviour (s)."""
        return float(self.rng.uniform(*CLOCK.lead))


def default_speed(rng, subject: Subject, speed, lo=CLOCK.speed_default[0], hi=CLOCK.speed_default[1]) -> float:
    """``speed`` checked, or drawn uniform in ``[lo, hi]``."""
    if speed is not None:
        lo_ok, hi_ok = CLOCK.speed_valid
        if not (lo_ok <= float(speed) <= hi_ok):
            raise ValidationError(f"speed must be in [{lo_ok:g}, {hi_ok:g}], got {speed!r}")
        return float(speed)
    return float(rng.uniform(lo, hi))


def default_amplitude(rng, subject: Subject, amplitude, side: str | None = None) -> float:
    """``amplitude`` checked, or the subject's jittered; times the side factor of a sided action."""
    if amplitude is not None:
        lo_ok, hi_ok = CLOCK.amplitude_valid
        if not (lo_ok <= float(amplitude) <= hi_ok):
            raise ValidationError(f"amplitude must be in [{lo_ok:g}, {hi_ok:g}], got {amplitude!r}")
        a = float(amplitude)
    else:
        v = subject.variability
        c = CLOCK.amplitude_clip
        a = subject.amplitude * float(np.clip(1.0 + v * rng.standard_normal(), 1 - c * v, 1 + c * v))
    return a * (subject.side_scale(side) if side in SIDES else 1.0)
