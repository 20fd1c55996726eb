"""Faults injected into a replayed pad stream (``footsee serve-pad --faults SPEC``): a seeded send plan.

``SPEC`` is a comma-separated list of ``kind=fraction[:parameter]``; each pad
frame suffers at most one fault, drawn with the seed:

=================  ==========================================================================
``drop=P``         the frame is not sent
``late=P[:D]``     the frame is sent ``D`` seconds of pad time late (default 1.5 pad periods),
                   after frames that follow it
``nan=P``          the frame is sent flagged as not a number (wire flag bit 0)
``flood=P``        every sensel at the pad's top level (a short flooding the pad)
``burst=P[:N]``    the frame is sent ``N`` times at once (default 10): a network flood
``garbage=P``      a malformed record in the frame's place (a pad frame 7 bytes short)
``seed=S``         the seed (default 0)
=================  ==========================================================================

Example: ``drop=0.03,late=0.02:0.2,seed=7``: 3 % dropped and 2 % sent 0.2 s
late, 5 % of the frames in all. :func:`send_plan` turns a recording's
timestamps and a :class:`FaultSpec` into the sends in time order, used by the
pad server (:mod:`footsee.live.server`) and the replay source alike.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..errors import ValidationError

__all__ = ["KINDS", "FaultSpec", "Send", "fault_kinds", "send_plan"]

#: What may happen to a frame (``"ok"``: nothing).
KINDS = ("ok", "drop", "late", "nan", "flood", "burst", "garbage")
_PARAM = {"late": "late_delay", "burst": "burst_size"}


@dataclass(frozen=True)
class FaultSpec:
    """Fractions of frames per fault kind, their parameters and the seed (see the module docstring)."""

    drop: float = 0.0
    late: float = 0.0
    nan: float = 0.0
    flood: float = 0.0
    burst: float = 0.0
    garbage: float = 0.0
    late_delay: float | None = None
    burst_size: int = 10
    seed: int = 0

    def __post_init__(self) -> None:
        total = 0.0
        for k in KINDS[1:]:
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and 0.0 <= v <= 1.0):
                raise ValidationError(f"faults: {k} must be a fraction in 0..1, got {v!r}")
            total += v
        if total > 1.0 + 1e-12:
            raise ValidationError(f"faults: the fractions add up to {total:g}, more than 1")
        if self.late_delay is not None and not (np.isfinite(self.late_delay) and 0 < self.late_delay <= 60):
            raise ValidationError(f"faults: the late delay must be in (0, 60] s, got {self.late_delay!r}")
        if not 1 <= int(self.burst_size) <= 1000:
            raise ValidationError(f"faults: a burst is 1..1000 copies, got {self.burst_size!r}")
        if not 0 <= int(self.seed) < 2**32:
            raise ValidationError(f"faults: seed must be in 0..2**32-1, got {self.seed!r}")

    @classmethod
    def parse(cls, text: str | None) -> "FaultSpec":
        """The spec of ``"drop=0.05,late=0.02:0.2,seed=3"`` (None or ``""``: no faults).

        >>> FaultSpec.parse("drop=0.05,late=0.02:0.2,seed=3")
        FaultSpec(drop=0.05, late=0.02, nan=0.0, flood=0.0, burst=0.0, garbage=0.0, late_delay=0.2, burst_size=10, seed=3)
        >>> FaultSpec.parse("lost=0.1")
        Traceback (most recent call last):
        ...
        footsee.errors.ValidationError: faults: unknown kind 'lost' (known: drop, late, nan, flood, burst, garbage, seed)
        """
        kw: dict = {}
        for item in (text or "").split(","):
            item = item.strip()
            if not item:
                continue
            key, eq, value = item.partition("=")
            key = key.strip()
            if key not in KINDS[1:] + ("seed",):
                raise ValidationError(f"faults: unknown kind {key!r} (known: {', '.join(KINDS[1:] + ('seed',))})")
            if not eq or key in kw:
                raise ValidationError(f"faults: {item!r} must be given once, as kind=value")
            frac, _, param = value.partition(":")
            try:
                if key == "seed":
                    kw["seed"] = int(frac)
                    continue
                kw[key] = float(frac)
                if param:
                    kw[_PARAM[key]] = int(param) if key == "burst" else float(param)
            except (ValueError, KeyError):
                raise ValidationError(f"faults: cannot read {item!r} (kind=fraction[:parameter])") from None
        return cls(**kw)

    @property
    def any(self) -> bool:
        return any(getattr(self, k) > 0 for k in KINDS[1:])

    def text(self) -> str:
        """The spec as ``parse`` reads it."""
        parts = []
        for f in fields(self):
            if f.name in KINDS and getattr(self, f.name) > 0:
                extra = getattr(self, _PARAM[f.name]) if f.name in _PARAM else None
                parts.append(f"{f.name}={getattr(self, f.name):g}" + ("" if extra is None else f":{extra:g}"))
        return ",".join(parts + [f"seed={self.seed}"])


def fault_kinds(n: int, spec: FaultSpec) -> np.ndarray:
    """Index into :data:`KINDS` for each of ``n`` frames (at most one fault each), drawn with ``spec.seed``."""
    p = np.array([getattr(spec, k) for k in KINDS[1:]], dtype=float)
    probs = np.concatenate(([max(0.0, 1.0 - p.sum())], p))
    rng = np.random.default_rng(spec.seed)
    return rng.choice(len(KINDS), size=n, p=probs / probs.sum())


@dataclass(frozen=True)
class Send:
    """One send of the plan: at ``at`` seconds after the replay starts (pad time / speed), frame ``index``, as ``kind``."""

    at: float
    index: int
    kind: str
    copy: int = 0


def send_plan(timestamps, rate: float, speed: float = 1.0, faults: FaultSpec | None = None) -> list[Send]:
    """The sends of a replay in time order: frame ``i`` when it ends, ``(t_i - t_0 + 1 / rate) / speed``.

    Faults follow ``faults``: dropped frames are absent, late ones move by the
    delay, bursts repeat a frame. Frames with equal send times keep their order.

    >>> [(s.at, s.index, s.kind) for s in send_plan([0.0, 0.5, 1.0], rate=2.0)]
    [(0.5, 0, 'ok'), (1.0, 1, 'ok'), (1.5, 2, 'ok')]
    """
    ts = np.asarray(timestamps, dtype=float)
    if not (np.isfinite(rate) and rate > 0 and np.isfinite(speed) and speed > 0):
        raise ValidationError(f"send_plan: rate and speed must be positive, got {rate!r} and {speed!r}")
    at = (ts - (ts[0] if len(ts) else 0.0) + 1.0 / rate) / speed
    kinds = fault_kinds(len(ts), faults) if faults is not None and faults.any else np.zeros(len(ts), dtype=int)
    delay = (faults.late_delay if faults is not None and faults.late_delay is not None else 1.5 / rate) / speed
    out = []
    for i, (t, k) in enumerate(zip(at, kinds)):
        kind = KINDS[k]
        if kind == "drop":
            continue
        if kind == "late":
            out.append(Send(float(t + delay), i, kind))
        elif kind == "burst":
            out.extend(Send(float(t), i, kind, c) for c in range(faults.burst_size))
        else:
            out.append(Send(float(t), i, kind))
    out.sort(key=lambda s: s.at)  # stable: ties keep their order
    return out
