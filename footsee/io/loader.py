"""Every mocap take below a folder: HDM05 ASF/AMC and BVH, in any mix.

:func:`find_takes` lists the takes (:class:`TakeRef`: the motion file, the
skeleton file an AMC needs, the performer, the frame rate) without reading
them; :func:`iter_takes` / :func:`load_takes` read them, optionally
retargeted onto the common 21-joint skeleton (:func:`footsee.retarget.to_common`).

Naming rules
------------
* An AMC is paired with the ASF beside it whose stem is the longest prefix of
  the AMC's stem followed by ``_``: ``HDM_bd.asf`` for ``HDM_bd_squat1Reps_001_120.amc``
  (CMU: ``01.asf`` for ``01_02.amc``). A missing ASF is a :class:`FormatError`.
* Performer: HDM05 ``HDM_<actor>_...`` gives the actor (``"bd"``, ``"bk"``,
  ``"dg"``); the Bandai-Namco takes (``dataset-<n>_...``) have one performer,
  ``"bandai"``; otherwise the ASF's stem (AMC) or the folder's name (BVH).
* Frame rate of an AMC: a trailing ``_<rate>`` in the stem (HDM05 ``..._120``),
  else 120 Hz. BVH files carry their own.
* The motion's name is the file's stem.

Retargeted (``common=True``), all takes of one performer get one foot model
pooled over their flat-foot frames (:func:`footsee.retarget.foot_model`), so
their feet are identical; ``feet="take"`` estimates each take's own.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from ..errors import FormatError
from ..motion import Motion
from .asf_amc import read_amc, read_asf
from .bvh import read_bvh

__all__ = ["TakeRef", "find_takes", "iter_takes", "load_takes", "load_take"]

_HDM05 = re.compile(r"^HDM_([A-Za-z]+)_")
_BANDAI = re.compile(r"^dataset-\d+_")
_RATE = re.compile(r"_(\d{2,4})$")
DEFAULT_AMC_RATE = 120.0


@dataclass(frozen=True)
class TakeRef:
    """One take on disk.

    ``path`` the motion file; ``kind`` ``"amc"`` or ``"bvh"``; ``skeleton``
    the ASF an AMC needs (``None`` for BVH); ``performer``; ``source`` the
    retargeting preset (``"hdm05"``, ``"bandai"`` or ``"auto"``); ``rate`` the
    AMC frame rate (``None`` for BVH, which stores it).
    """

    path: Path
    kind: str
    skeleton: Path | None
    performer: str
    source: str
    rate: float | None = None

    @property
    def name(self) -> str:
        return self.path.stem


def _asf_for(amc: Path, asfs: dict[str, Path]) -> Path:
    stem = amc.stem
    best = None
    for s, p in asfs.items():
        if stem.startswith(s + "_") and (best is None or len(s) > len(best)):
            best = s
    if best is None:
        m = _HDM05.match(stem)
        want = f"HDM_{m.group(1)}.asf" if m else "an .asf whose name is a prefix of the take's name"
        raise FormatError(amc, None, f"no skeleton for this take: expected {want} in {amc.parent}")
    return asfs[best]


def find_takes(folder) -> list[TakeRef]:
    """Every ``.amc`` and ``.bvh`` take below ``folder`` (recursively), sorted by path.

    Raises
    ------
    FormatError
        If ``folder`` does not exist or an AMC has no ASF beside it.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FormatError(folder, None, "mocap folder not found")
    files = sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in (".amc", ".bvh"))
    asf_by_dir: dict[Path, dict[str, Path]] = {}
    refs = []
    for p in files:
        if p.suffix.lower() == ".amc":
            if p.parent not in asf_by_dir:
                asf_by_dir[p.parent] = {q.stem: q for q in p.parent.iterdir()
                                        if q.is_file() and q.suffix.lower() == ".asf"}
            asf = _asf_for(p, asf_by_dir[p.parent])
            m = _HDM05.match(p.stem)
            performer = m.group(1) if m else asf.stem
            r = _RATE.search(p.stem)
            rate = float(r.group(1)) if r and 10 <= int(r.group(1)) <= 2000 else DEFAULT_AMC_RATE
            refs.append(TakeRef(p, "amc", asf, performer, "hdm05" if m else "auto", rate))
        else:
            bandai = bool(_BANDAI.match(p.stem))
            refs.append(TakeRef(p, "bvh", None, "bandai" if bandai else p.parent.name,
                                "bandai" if bandai else "auto"))
    return refs



def _load_source(ref: TakeRef, skeletons: dict) -> Motion:
    if ref.kind == "amc":
        sk = skeletons.get(ref.skeleton)
        if sk is None:
            sk = read_asf(ref.skeleton)
            skeletons[ref.skeleton] = sk
        return read_amc(ref.path, sk, rate=ref.rate or DEFAULT_AMC_RATE, performer=ref.performer)
    if ref.kind == "bvh":
        return read_bvh(ref.path).with_(performer=ref.performer)
    raise ValueError(f"unknown take kind {ref.kind!r}")


def load_take(ref: TakeRef, common: bool = True, skeletons: dict | None = None, foot=None) -> Motion:
    """Read one take (retargeted onto the common skeleton when ``common``).

    ``skeletons`` caches parsed ASF files by path across calls; ``foot`` is a
    :class:`footsee.retarget.FootModel` to use (default: estimated from this take).
    """
    m = _load_source(ref, {} if skeletons is None else skeletons)
    if common:
        from ..retarget import to_common

        m = to_common(m, ref.source, foot=foot)
    return m


def iter_takes(folder_or_refs, common: bool = True, progress: bool = True, feet: str = "performer") -> Iterator[Motion]:
    """Read the takes one by one (a folder, or a list of :class:`TakeRef`).

    ASF skeletons are parsed once per actor. With ``common``, ``feet``
    chooses where the foot sites come from: ``"performer"`` (one
    :func:`footsee.retarget.foot_model` pooled over all takes of the same
    performer and source, so every take of a performer has the same feet;
    the takes are then read performer by performer, in order of first
    appearance) or ``"take"`` (each take on its own).
    """
    if feet not in ("performer", "take"):
        raise ValueError(f"feet must be 'performer' or 'take', got {feet!r}")
    refs = find_takes(folder_or_refs) if isinstance(folder_or_refs, (str, Path)) else list(folder_or_refs)
    from tqdm.auto import tqdm

    bar = tqdm(total=len(refs), desc="mocap takes", unit="take", disable=not progress)
    skeletons: dict = {}
    try:
        if not common or feet == "take":
            for ref in refs:
                yield load_take(ref, common=common, skeletons=skeletons)
                bar.update()
            return
        from ..retarget import to_common_pooled

        groups: dict[tuple, list[TakeRef]] = {}
        for ref in refs:
            groups.setdefault((ref.performer, ref.source, ref.kind), []).append(ref)
        for group in groups.values():
            sources = []
            for ref in group:
                sources.append(_load_source(ref, skeletons))
                bar.update()
            yield from to_common_pooled(sources, group[0].source)
    finally:
        bar.close()


def load_takes(folder_or_refs, common: bool = True, progress: bool = True, feet: str = "performer") -> list[Motion]:
    """All takes below a folder as a list of motions (see :func:`iter_takes`)."""
    return list(iter_takes(folder_or_refs, common=common, progress=progress, feet=feet))
