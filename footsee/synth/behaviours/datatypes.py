"""What a behaviour is: the generated motion with its label, onset, end, contacts and load; a neutral stance."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ValidationError
from ...labels import Segment, parse_class
from ...motion import Motion
from ...sole import sole_site_names

__all__ = ["RATE", "CONTACT_THRESHOLD", "SOLE_SITES", "Behaviour", "Stance"]

#: Motion frame rate of the behaviours (Hz), the paper's mocap rate (§4.1).
RATE = 60.0

#: Height (m) below which a sole site counts as touching the floor (the pad simulator's full-contact
#: height, :class:`~footsee.synth.pad_model.PadModelParams` ``contact_full_height``).
CONTACT_THRESHOLD = 0.005

#: The sole sites of the common skeleton, per side (names from :mod:`footsee.sole`).
SOLE_SITES = {side: sole_site_names(side) for side in ("left", "right")}


@dataclass(frozen=True, eq=False)
class Behaviour:
    """One generated behaviour.

    Parameters
    ----------
    motion
        The 60 Hz motion; its first and last frames are the neutral stance.
    label
        Class key (``kick/left/high``, ``quiet/-/-`` ...).
    onset, end
        Motion frames ``[onset, end)`` of the action proper; before and after
        are short lead-in/out stretches at the neutral stance.
    meta
        Sorted ``(name, value)`` pairs. All: ``speed`` (rate factor, 1
        nominal), ``duration`` (s, onset to end), ``hold`` (s) and
        ``amplitude`` (extent factor); kicks ``target_ankle_height`` (m);
        punches ``wrist_elevation`` (deg); steps ``distance``,
        ``displacement_x``/``_z`` (m), ``clearance`` (m), ``crossover``;
        steps and kicks ``apa_x``/``apa_z`` (m: the planned COP's APA peak
        relative to the quiet-standing COM, world x and z); weight transfers
        ``amount`` (m); quiet standing ``duration`` only.
    contacts
        ``(T, 2)`` bool: left, right foot touching the floor (any sole site
        below :data:`CONTACT_THRESHOLD`).
    load
        ``(T, 2)`` share of body weight on the left and right foot: the lever
        rule of the centre of pressure between the feet's contact points
        (1/0 in single support), the COP being that of the planned COM as a
        point mass, ``p = x - h x'' / g`` (the pad simulator's relation,
        vertical acceleration neglected). Sums to 1 per frame.
    """

    motion: Motion
    label: str
    onset: int
    end: int
    meta: tuple = ()
    contacts: np.ndarray | None = None
    load: np.ndarray | None = None

    def __post_init__(self) -> None:
        parse_class(self.label)
        T = self.motion.n_frames
        if abs(self.motion.rate - RATE) > 1e-9:
            raise ValidationError(f"Behaviour {self.label}: motion rate must be {RATE} Hz, got {self.motion.rate}")
        if not (0 <= self.onset < self.end <= T):
            raise ValidationError(
                f"Behaviour {self.label}: onset/end frames [{self.onset}, {self.end}) do not fit {T} frames")
        for name in ("contacts", "load"):
            a = getattr(self, name)
            if a is not None:
                a = np.asarray(a)
                if a.shape != (T, 2):
                    raise ValidationError(f"Behaviour {self.label}: {name} must have shape ({T}, 2), got {a.shape}")
                a = a.copy()
                a.setflags(write=False)
                object.__setattr__(self, name, a)
        object.__setattr__(self, "meta", tuple(sorted(dict(self.meta).items())))

    @property
    def n_frames(self) -> int:
        return self.motion.n_frames

    def get(self, name: str, default=None):
        """A meta value by name."""
        return dict(self.meta).get(name, default)

    def segment(self, offset: int = 0, ratio: int = 5) -> Segment:
        """The action as a labelled :class:`~footsee.labels.Segment`, shifted by ``offset`` motion frames."""
        return Segment.from_motion_frames(self.label, self.onset + offset, self.end + offset, ratio,
                                          dict(self.meta))


@dataclass(frozen=True, eq=False)
class Stance:
    """A subject's neutral stance (world frame, metres, radians).

    ``ankles`` ``(2, 3)`` and ``yaws`` ``(2,)`` of the left and right foot
    (flat on the floor), ``pelvis`` the root position, ``com`` the
    whole-body COM, ``wrists``/``hinges`` ``(2, 3)`` the wrist targets and
    elbow hinge directions in the chest frame, ``foot_centres`` ``(2, 3)``
    the middle of each sole on the floor.
    """

    ankles: np.ndarray
    yaws: np.ndarray
    pelvis: np.ndarray
    com: np.ndarray
    wrists: np.ndarray
    hinges: np.ndarray
    foot_centres: np.ndarray
