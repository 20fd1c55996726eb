"""Quiet standing: the neutral stance with natural postural sway, both feet planted."""

from __future__ import annotations

import numpy as np

from ...errors import ValidationError
from ...labels import QUIET
from ..subject import Subject
from .action_params import QUIET_STANDING
from .blocks import sway
from .datatypes import RATE, Behaviour
from .solve import finish
from .stance import new_plan

__all__ = ["quiet_standing"]


def quiet_standing(subject: Subject, rng: np.random.Generator, duration: float | None = None) -> Behaviour:
    """Quiet standing with natural postural sway, both feet planted.

    Parameters
    ----------
    duration
        Seconds (default: uniform in ``QUIET_STANDING.duration``, [2, 6] s).

    The COM sways by filtered noise (see :func:`~footsee.synth.behaviours.blocks.sway`): AP RMS
    ``subject.sway_ap`` (database subject 5 mm), ML ``subject.sway_ml``
    (3 mm), power below ~1 Hz; for healthy young adults' COP Prieto et al.
    (1996) report sway of this order (a few mm RMS, AP > ML), and the COM
    sways somewhat less than the COP (Winter 1995).
    """
    if duration is None:
        duration = float(rng.uniform(*QUIET_STANDING.duration))
    lo, hi = QUIET_STANDING.duration_valid
    if not (lo <= duration <= hi):
        raise ValidationError(f"quiet_standing: duration must be in [{lo:g}, {hi:g}] s, got {duration!r}")
    plan = new_plan(subject, duration)
    sway(plan, rng)
    return finish(plan, QUIET, 0.0, plan.t[-1] + 1.0 / RATE, {"duration": float(plan.t[-1])})
