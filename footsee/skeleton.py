"""Skeletons and forward kinematics.

A :class:`Skeleton` is a tree of joints (names, parents, rest offsets in the
parent's frame, metres) plus *sites*: extra points fixed to a joint (the foot's
heel, ball and toe tip, which the pad simulator needs). Forward kinematics is
written once, on plain xyzw arrays (:func:`fk_arrays`): batched over any
leading shape of frames, one joint depth at a time, with the offsets applied
as matrix products; :func:`forward_kinematics` is its
``scipy.spatial.transform.Rotation`` face.

The paper's skeleton (§4.1) has 21 joints of 3 DOF, root at the base of the
spine: pelvis, spine, chest, neck, head; per side hip, knee, ankle, toe,
clavicle, shoulder, elbow, wrist. :func:`common_skeleton` builds it from a body
height with anthropometric proportions (Winter, *Biomechanics and Motor Control
of Human Movement*, 4th ed., 2009, Fig. 4.1); in its rest pose (all local
rotations identity) the body stands upright facing +Z with the arms hanging,
and every joint frame is aligned with the world.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.spatial.transform import Rotation

from . import quat as _quat
from .errors import ValidationError

__all__ = [
    "Site",
    "FootGeometry",
    "Skeleton",
    "forward_kinematics",
    "fk_arrays",
    "common_skeleton",
    "COMMON_JOINTS",
    "SIDES",
    "mirror_name",
]

SIDES = ("left", "right")
_SIDE_SUFFIX = {"left": "_l", "right": "_r"}

#: Joint names of the paper's 21-joint skeleton, parents listed before children.
COMMON_JOINTS: tuple[str, ...] = (
    "pelvis", "spine", "chest", "neck", "head",
    "hip_l", "knee_l", "ankle_l", "toe_l",
    "hip_r", "knee_r", "ankle_r", "toe_r",
    "clavicle_l", "shoulder_l", "elbow_l", "wrist_l",
    "clavicle_r", "shoulder_r", "elbow_r", "wrist_r",
)
_COMMON_PARENTS = {
    "pelvis": None, "spine": "pelvis", "chest": "spine", "neck": "chest", "head": "neck",
    "hip_l": "pelvis", "knee_l": "hip_l", "ankle_l": "knee_l", "toe_l": "ankle_l",
    "hip_r": "pelvis", "knee_r": "hip_r", "ankle_r": "knee_r", "toe_r": "ankle_r",
    "clavicle_l": "chest", "shoulder_l": "clavicle_l", "elbow_l": "shoulder_l", "wrist_l": "elbow_l",
    "clavicle_r": "chest", "shoulder_r": "clavicle_r", "elbow_r": "shoulder_r", "wrist_r": "elbow_r",
}

# Left/right name patterns, tried in order: (regex for a left name, replacement
# giving the right name). Covers the common skeleton (_l/_r), BVH (_L/_R,
# Left/Right) and ASF (lfemur/rfemur).
_MIRROR_PATTERNS = (
    (r"_l$", "_r"), (r"_r$", "_l"),
    (r"_L$", "_R"), (r"_R$", "_L"),
    (r"^l(?=[a-z])", "r"), (r"^r(?=[a-z])", "l"),
    (r"Left", "Right"), (r"Right", "Left"),
    (r"left", "right"), (r"right", "left"),
    (r"^L_", "R_"), (r"^R_", "L_"),
)


def mirror_name(name: str, names: set[str] | None = None) -> str:
    """The left/right counterpart of a joint or site name (itself if none).

    With ``names`` given, only a counterpart that exists in it is accepted.

    >>> mirror_name("ankle_l")
    'ankle_r'
    >>> mirror_name("lfemur", {"lfemur", "rfemur"})
    'rfemur'
    >>> mirror_name("pelvis")
    'pelvis'
    """
    for pat, rep in _MIRROR_PATTERNS:
        if re.search(pat, name):
            cand = re.sub(pat, rep, name, count=1)
            if names is None or cand in names:
                return cand
    return name


@dataclass(frozen=True)
class Site:
    """A point fixed to a joint: ``offset`` (metres) in that joint's frame."""

    name: str
    joint: int
    offset: tuple[float, float, float]


@dataclass(frozen=True)
class FootGeometry:
    """The sole's extent (metres), for the pad simulator.

    ``length`` heel to toe tip, ``width`` across the metatarsal heads,
    ``ankle_height`` ankle joint above the sole in neutral stance.
    """

    length: float
    width: float
    ankle_height: float

    def __post_init__(self) -> None:
        for name in ("length", "width", "ankle_height"):
            v = getattr(self, name)
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)) \
                    or not (np.isfinite(v) and v > 0):
                raise ValidationError(f"FootGeometry: {name} must be a positive number of metres, got {v!r}")


@dataclass(frozen=True, eq=False)
class Skeleton:
    """Joint names, parents, rest offsets; optional sites, roles and foot geometry.

    Parameters
    ----------
    names
        Unique joint names; joint 0 is the root.
    parents
        Parent index of each joint, -1 for the root; every parent comes before
        its children.
    offsets
        ``(J, 3)`` rest offset of each joint from its parent, in the parent's
        frame (metres). The root's offset is ignored by FK (the root position
        comes from the motion).
    sites
        Extra points fixed to joints (heel, ball, toe tip of each foot).
    roles
        Map from role names (``"hip_l"``, ``"knee_r"``, ...) to joint names,
        for skeletons whose own names differ from the common ones.
    foot
        Sole geometry for the pad simulator.
    """

    names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: np.ndarray
    sites: tuple[Site, ...] = ()
    roles: tuple[tuple[str, str], ...] = ()
    foot: FootGeometry | None = None
    name: str = ""
    _index: dict = field(default=None, repr=False, compare=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        parents = tuple(int(p) for p in self.parents)
        off = np.asarray(self.offsets, dtype=float)
        J = len(names)
        if J == 0:
            raise ValidationError("Skeleton: no joints")
        if len(set(names)) != J:
            dup = sorted({n for n in names if names.count(n) > 1})
            raise ValidationError(f"Skeleton: duplicate joint names {dup}")
        if len(parents) != J:
            raise ValidationError(f"Skeleton: {J} names but {len(parents)} parents")
        if parents[0] != -1:
            raise ValidationError("Skeleton: joint 0 must be the root (parent -1)")
        for j, p in enumerate(parents[1:], start=1):
            if not (0 <= p < j):
                raise ValidationError(
                    f"Skeleton: joint {j} ({names[j]}) has parent {p}; parents must come before children"
                )
        if off.shape != (J, 3):
            raise ValidationError(f"Skeleton: offsets must have shape ({J}, 3), got {off.shape}")
        if not np.all(np.isfinite(off)):
            raise ValidationError("Skeleton: offsets hold NaN or infinity")
        for s in self.sites:
            if not (0 <= s.joint < J):
                raise ValidationError(f"Skeleton: site {s.name} is on joint {s.joint}, which does not exist")
            if len(s.offset) != 3 or not np.all(np.isfinite(np.asarray(s.offset, dtype=float))):
                raise ValidationError(f"Skeleton: site {s.name} has offset {s.offset!r}, not 3 finite numbers")
        if any(p != q for p, q in zip(self.parents, parents)):
            raise ValidationError(f"Skeleton: parents must be whole numbers, got {tuple(self.parents)!r}")
        off = off.copy()
        off.setflags(write=False)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "parents", parents)
        object.__setattr__(self, "offsets", off)
        object.__setattr__(self, "_index", {n: i for i, n in enumerate(names)})

    # -- lookup ----------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Index of a joint by name."""
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"skeleton {self.name or ''} has no joint {name!r}") from None

    def role(self, role: str, side: str | None = None) -> int:
        """Index of the joint that plays a role: ``role("ankle", "left")`` or ``role("pelvis")``.

        Roles are the common skeleton's names (``hip_l``, ``knee_r``, ...);
        a skeleton with other names maps them through ``roles``.
        """
        key = role if side is None else role + _SIDE_SUFFIX[_side(side)]
        mapped = dict(self.roles).get(key, key)
        return self.index(mapped)

    def has_role(self, role: str, side: str | None = None) -> bool:
        try:
            self.role(role, side)
            return True
        except KeyError:
            return False

    def site_index(self, name: str) -> int:
        for i, s in enumerate(self.sites):
            if s.name == name:
                return i
        raise KeyError(f"skeleton has no site {name!r}")

    def children(self, j: int) -> list[int]:
        return [k for k, p in enumerate(self.parents) if p == j]

    def bone_lengths(self) -> np.ndarray:
        return np.linalg.norm(self.offsets, axis=1)

    # -- transforms ------------------------------------------------------------
    def mirror_map(self) -> np.ndarray:
        """For each joint, the index of its left/right counterpart (itself on the midline)."""
        s = set(self.names)
        return np.array([self.index(mirror_name(n, s)) for n in self.names])

    def mirrored(self) -> "Skeleton":
        """The mirror image (x -> -x): joint j takes the reflected offset of its counterpart.

        Requires a left/right symmetric topology (true of every skeleton here).
        """
        m = self.mirror_map()
        for j, p in enumerate(self.parents):
            if p >= 0 and self.parents[m[j]] != m[p]:
                raise ValidationError(
                    f"Skeleton.mirrored: topology is not left/right symmetric at joint {self.names[j]}"
                )
        off = self.offsets[m] * np.array([-1.0, 1.0, 1.0])
        site_names = {s.name for s in self.sites}
        by_name = {s.name: s for s in self.sites}
        sites = []
        for s in self.sites:
            src = by_name[mirror_name(s.name, site_names)]
            o = np.asarray(src.offset) * np.array([-1.0, 1.0, 1.0])
            sites.append(Site(s.name, int(m[src.joint]), tuple(float(v) for v in o)))
        return Skeleton(self.names, self.parents, off, tuple(sites), self.roles, self.foot,
                        (self.name + " (mirrored)").strip())

    def scaled(self, factor: float) -> "Skeleton":
        """All lengths times ``factor``."""
        sites = tuple(Site(s.name, s.joint, tuple(float(v) * factor for v in s.offset)) for s in self.sites)
        foot = None
        if self.foot is not None:
            foot = FootGeometry(self.foot.length * factor, self.foot.width * factor,
                                self.foot.ankle_height * factor)
        return Skeleton(self.names, self.parents, self.offsets * factor, sites, self.roles, foot, self.name)

    def rest_positions(self) -> np.ndarray:
        """World positions of the joints in the rest pose with the root at the origin, (J, 3)."""
        pos, _ = forward_kinematics(self, Rotation.identity(shape=(1, self.n_joints)), np.zeros((1, 3)))
        return pos[0]

    def height(self) -> float:
        """Rest-pose height from the lowest site/joint to the highest joint."""
        pos = self.rest_positions()
        ys = pos[:, 1]
        if self.sites:
            rots = Rotation.identity(shape=(1, self.n_joints))
            ys = np.concatenate([ys, site_positions(self, pos[None], rots)[0, :, 1]])
        return float(ys.max() - ys.min())


def _side(side: str) -> str:
    s = side.lower()
    if s in ("l", "left"):
        return "left"
    if s in ("r", "right"):
        return "right"
    raise ValueError(f"side must be 'left' or 'right', got {side!r}")


@lru_cache(maxsize=64)
def _fk_plan(parents: tuple[int, ...], joints: tuple[int, ...] | None):
    """What FK must visit for ``joints`` (ancestors included), precomputed once per skeleton and request.

    Returns ``(needed, levels, inner, where)``: ``needed`` the joint indices
    visited (root first, parents before children); ``levels`` one
    ``(children, parents, inner_children, their_parents)`` tuple of index
    arrays into ``needed`` per depth (``inner_children``: the children that
    are themselves parents of a visited joint, whose world rotation is
    needed); ``inner`` those joints as a mask; ``where`` the rows of
    ``joints`` in ``needed`` (None for all joints).
    """
    J = len(parents)
    keep = np.zeros(J, dtype=bool)
    for j in (range(J) if joints is None else joints):
        while j >= 0 and not keep[j]:
            keep[j] = True
            j = parents[j]
    needed = np.flatnonzero(keep)
    row = np.full(J, -1)
    row[needed] = np.arange(needed.size)
    depth = np.zeros(J, dtype=int)
    for j in range(1, J):
        depth[j] = depth[parents[j]] + 1
    inner = np.zeros(needed.size, dtype=bool)
    for j in needed[1:]:
        inner[row[parents[j]]] = True
    levels = []
    for d in range(1, int(depth[needed].max(initial=0)) + 1):
        kids = row[needed[depth[needed] == d]]
        par = row[np.array([parents[k] for k in needed[kids]], dtype=int)]
        levels.append((kids, par, kids[inner[kids]], par[inner[kids]]))
    where = None if joints is None else row[np.array(joints, dtype=int)]
    for a in (needed, inner, where, *[x for lv in levels for x in lv]):
        if a is not None:
            a.setflags(write=False)
    return needed, tuple(levels), inner, where


@lru_cache(maxsize=64)
def _chain_plan(skeleton: Skeleton, joints: tuple[int, ...]):
    """Each wanted joint's path from the root, padded at the leaf end to one length, and the offsets along it.

    Returns ``(C (K, L), O (K, L, 3))``; a padded entry repeats the leaf with a
    zero offset (its rotation multiplies a zero vector); the root's own
    offset is not used.
    """
    parents = skeleton.parents
    chains = []
    for j in joints:
        path = []
        while j >= 0:
            path.append(j)
            j = parents[j]
        chains.append(path[::-1])
    L = max(len(c) for c in chains)
    C = np.array([c + [c[-1]] * (L - len(c)) for c in chains], dtype=int)
    pad = np.array([[False] * len(c) + [True] * (L - len(c)) for c in chains], dtype=bool)
    O = np.where(pad[..., None], 0.0, skeleton.offsets[C])
    C.setflags(write=False)
    O.setflags(write=False)
    return C, O


def _chain_positions(skeleton: Skeleton, q: np.ndarray, root: np.ndarray, joints: tuple[int, ...]) -> np.ndarray:
    """Positions of a few joints, each chain evaluated from its leaf up: ``p = root + R_0 (o_1 + R_1 (o_2 + ...))``."""
    C, O = _chain_plan(skeleton, joints)
    L = C.shape[1]
    if L == 1:
        return np.repeat(root[..., None, :], len(joints), axis=-2)
    R = _quat.to_matrix(q[..., C[:, :-1], :])             # (..., K, L-1, 3, 3)
    v = O[:, L - 1]
    for lv in range(L - 2, 0, -1):
        v = O[:, lv] + (R[..., lv, :, :] @ v[..., None])[..., 0]
    return root[..., None, :] + (R[..., 0, :, :] @ v[..., None])[..., 0]


def fk_arrays(skeleton: Skeleton, quats, root_positions, joints=None, *, world_rotations: bool = False):
    """Forward kinematics on xyzw arrays: world positions (and rotations) of joints.

    The project's one FK. Joints are visited one depth level at a time (all
    joints of a level in one vectorized step), so a leg chain or a whole
    skeleton costs a handful of numpy calls whatever the batch.

    Parameters
    ----------
    skeleton
        The skeleton.
    quats
        ``(..., J, 4)`` local joint rotations, xyzw (unit norm).
    root_positions
        ``(..., 3)`` world position of the root joint.
    joints
        Joint indices wanted (default: all). Only they and their ancestors are
        computed: the two ankles of the common skeleton visit 7 of 21 joints.
    world_rotations
        Also return the world rotations of the wanted joints.

    Returns
    -------
    positions : ndarray, shape (..., K, 3)
        ``K = len(joints)`` (or ``J``), in the order asked for.
    world : ndarray, shape (..., K, 4), only with ``world_rotations``
        World rotations, xyzw: the products ``parent world * local`` down the
        chain (the sign of each product kept, as ``Rotation`` composition
        keeps it).

    Notes
    -----
    The positions of a few ``joints`` (without ``world_rotations``) are
    evaluated from each leaf up, all chains at once:
    ``p = root + R_0 (o_1 + R_1 (o_2 + ... R_{m-2} o_{m-1}))`` with ``R`` the
    local rotation matrices (:func:`footsee.quat.to_matrix`) -- three matrix
    products for the two ankles of the common skeleton. Otherwise the joints
    are visited one depth level at a time: without ``world_rotations`` the
    world rotations are composed as matrices (``R_world[j] = R_world[parent]
    R_local[j]``) and each offset applied by a matrix product (``p[j] =
    p[parent] + R_world[parent] o_j``); with them the world rotations are
    chained as quaternion products (:func:`footsee.quat.mul`) and turned into
    matrices once for the offsets.

    Examples
    --------
    >>> sk = Skeleton(("a", "b"), (-1, 0), np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    >>> q = np.array([[[0.0, 0.0, np.sqrt(0.5), np.sqrt(0.5)], [0.0, 0.0, 0.0, 1.0]]])  # a: 90 deg about Z
    >>> np.round(fk_arrays(sk, q, np.zeros((1, 3)))[0], 12) + 0.0
    array([[0., 0., 0.],
           [0., 1., 0.]])
    """
    q = np.asarray(quats, dtype=float)
    root = np.asarray(root_positions, dtype=float)
    J = skeleton.n_joints
    if q.shape[-2:] != (J, 4):
        raise ValidationError(f"fk_arrays: quats must end in ({J}, 4), got shape {q.shape}")
    lead = q.shape[:-2]
    if root.shape != lead + (3,):
        raise ValidationError(f"fk_arrays: root_positions must have shape {lead + (3,)}, got {root.shape}")
    if joints is None or type(joints) is tuple:
        key = joints
    else:
        key = tuple(int(j) for j in np.atleast_1d(joints))
    if key is not None and not world_rotations:
        return _chain_positions(skeleton, q, root, key)
    needed, levels, inner, where = _fk_plan(skeleton.parents, key)
    n = needed.size
    d = len(lead)
    # joint axis first: each level gathers and scatters whole contiguous blocks of frames
    ql = q[..., needed, :].transpose((d,) + tuple(range(d)) + (d + 1,))  # (n, ..., 4)
    pos = np.empty((n,) + lead + (3,))
    pos[0] = root
    offs = skeleton.offsets[needed].reshape((n,) + (1,) * len(lead) + (3, 1))
    if world_rotations:
        qw = np.empty_like(ql)
        qw[0] = ql[0]
        for kids, par, _, _ in levels:
            qw[kids] = _quat.mul(qw[par], ql[kids])
        R = _quat.to_matrix(qw)
    else:
        R = np.empty((n,) + lead + (3, 3))
        R[inner] = _quat.to_matrix(ql[inner])
        for _, _, ik, ip in levels:
            if ik.size:
                R[ik] = R[ip] @ R[ik]
    for kids, par, _, _ in levels:
        pos[kids] = pos[par] + (R[par] @ offs[kids])[..., 0]
    if where is not None:
        pos = pos[where]
        if world_rotations:
            qw = qw[where]
    back = tuple(range(1, d + 1)) + (0, d + 1)
    pos = pos.transpose(back)
    return (pos, qw.transpose(back)) if world_rotations else pos


def forward_kinematics(skeleton: Skeleton, rotations: Rotation, root_positions: np.ndarray):
    """World positions and rotations of every joint (:func:`fk_arrays` on ``Rotation`` input).

    Parameters
    ----------
    skeleton
        The skeleton.
    rotations
        Local joint rotations, a ``Rotation`` of shape ``(..., J)``.
    root_positions
        ``(..., 3)`` world position of the root joint.

    Returns
    -------
    positions : ndarray, shape (..., J, 3)
    world_rotations : Rotation, shape (..., J)
    """
    J = skeleton.n_joints
    if rotations.shape[-1:] != (J,):
        raise ValidationError(f"forward_kinematics: rotations must have last dim {J}, got shape {rotations.shape}")
    root = np.asarray(root_positions, dtype=float)
    lead = rotations.shape[:-1]
    if root.shape != lead + (3,):
        raise ValidationError(f"forward_kinematics: root_positions must have shape {lead + (3,)}, got {root.shape}")
    pos, qw = fk_arrays(skeleton, rotations.as_quat(), root, world_rotations=True)
    return pos, Rotation.from_quat(qw)


def site_positions(skeleton: Skeleton, positions: np.ndarray, world_rotations: Rotation) -> np.ndarray:
    """World positions of the skeleton's sites, ``(..., S, 3)``, from FK results."""
    if not skeleton.sites:
        return np.zeros(positions.shape[:-2] + (0, 3))
    joints = np.array([s.joint for s in skeleton.sites])
    offs = np.array([s.offset for s in skeleton.sites], dtype=float)
    rw = Rotation.from_quat(world_rotations.as_quat()[..., joints, :])
    return positions[..., joints, :] + rw.apply(np.array(np.broadcast_to(offs, rw.shape + (3,))))


def common_skeleton(height: float = 1.75, name: str = "common") -> Skeleton:
    """The paper's 21-joint skeleton scaled to a body ``height`` (metres).

    Proportions are fractions of height from Winter (2009), Fig. 4.1: hip joint
    at 0.530 H, knee 0.285 H, ankle 0.039 H, shoulder 0.818 H, upper arm
    0.186 H, forearm 0.146 H, foot length 0.152 H, foot width 0.055 H. The
    ankle sits a quarter of the foot length in front of the heel and the
    metatarsal heads (the toe joint) at 73 % of the foot length.

    >>> sk = common_skeleton(1.75)
    >>> sk.n_joints
    21
    >>> round(sk.height(), 2)
    1.75
    """
    H = float(height)
    if not (0.5 < H < 2.8):
        raise ValidationError(f"common_skeleton: implausible body height {H} m")
    foot_len = 0.152 * H
    foot_w = 0.055 * H
    ankle_h = 0.039 * H
    heel_back = 0.25 * foot_len
    ball_fwd = 0.73 * foot_len - heel_back
    toe_h = 0.012 * H  # metatarsophalangeal joint centre above the sole
    hip_h, knee_h = 0.530 * H, 0.285 * H
    pelvis_h = hip_h + 0.030 * H
    hip_dx = 0.050 * H
    off = {
        "pelvis": (0.0, pelvis_h, 0.0),
        "spine": (0.0, 0.080 * H, 0.0),
        "chest": (0.0, 0.110 * H, 0.0),
        "neck": (0.0, 0.100 * H, 0.0),
        "head": (0.0, 0.050 * H, 0.0),
        "hip": (hip_dx, hip_h - pelvis_h, 0.0),
        "knee": (0.0, knee_h - hip_h, 0.0),
        "ankle": (0.0, ankle_h - knee_h, 0.0),
        "toe": (0.0, toe_h - ankle_h, ball_fwd),
        "clavicle": (0.020 * H, 0.050 * H, 0.0),
        "shoulder": (0.110 * H, 0.008 * H, 0.0),
        "elbow": (0.0, -0.186 * H, 0.0),
        "wrist": (0.0, -0.146 * H, 0.0),
    }
    offsets = []
    for jn in COMMON_JOINTS:
        base, _, suffix = jn.partition("_")
        o = np.array(off[base])
        if suffix == "r":
            o[0] = -o[0]
        offsets.append(o)
    index = {n: i for i, n in enumerate(COMMON_JOINTS)}
    parents = tuple(-1 if _COMMON_PARENTS[n] is None else index[_COMMON_PARENTS[n]] for n in COMMON_JOINTS)
    sites = []
    for sfx in ("l", "r"):
        a = index[f"ankle_{sfx}"]
        t = index[f"toe_{sfx}"]
        sites += [
            Site(f"heel_{sfx}", a, (0.0, -ankle_h, -heel_back)),
            Site(f"ball_{sfx}", t, (0.0, -toe_h, 0.0)),
            Site(f"toetip_{sfx}", t, (0.0, -toe_h, foot_len - heel_back - ball_fwd)),
        ]
    # The head joint sits at the skull's base; the crown is 0.13 H above it.
    # We keep the joint list to the paper's 21 and account for the crown only
    # in height(): shift the offsets so that the rest pose spans exactly H.
    sk = Skeleton(COMMON_JOINTS, parents, np.array(offsets), tuple(sites), (),
                  FootGeometry(foot_len, foot_w, ankle_h), name)
    head_y = sk.rest_positions()[index["head"], 1] + pelvis_h  # above the sole
    crown = H - head_y  # distance from the head joint to the crown
    sk_sites = list(sk.sites) + [Site("crown", index["head"], (0.0, crown, 0.0))]
    return Skeleton(COMMON_JOINTS, parents, np.array(offsets), tuple(sk_sites), (),
                    FootGeometry(foot_len, foot_w, ankle_h), name)
