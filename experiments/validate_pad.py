"""Validate the pad simulator against real plantar pressure (unit-free metrics).

Real data (``../shared/data``, see its MANIFEST):

* the Tekscan F-Scan **in-shoe** recording of a left foot walking overground
  (``FrasP01L.asf``, 5.08 mm, 31.25 Hz, kPa; 5 complete stance phases);
* the MUN104 template (mean peak plantar pressure of 104 subjects, barefoot;
  unit and pitch unknown);
* the SpeedPP2DS **barefoot** floor-plate trials of the optional package
  ``jiku-data`` (Pataky et al. 2008, J Biomech 41:1987; read by
  :mod:`footsee.io.jiku`): 10 subjects, one foot contact per trial, 500 Hz,
  unit and pitch not stated. The reader assumes 5.08 mm square sensels; then
  the peak footprints are 244-301 mm long with a median length/width of 2.9
  (F-Scan 3.1, the simulation 3.0), while the 7.62 x 5.08 mm sensels of some
  plates would make their length/width 1.9 or 4.3. Used here: the 20
  normal-speed trials of every subject (:func:`speedpp2ds_stances`; 200
  stances of 0.53-0.69 s).

Simulated data: the Bandai-Namco walk ``dataset-1_walk_normal_001.bvh``
retargeted to the common skeleton, run through
:func:`footsee.synth.pad_model.simulate_pad` on a *virtual plate* under each
stance foot (5.08 mm pitch like F-Scan, 60 Hz: the walk travels metres, the
paper's pad would lose it). Right-foot stances are mirrored to look like left
ones.

Every metric is unit-free or in seconds, computed the same way for real and
simulated stances by :func:`stance_metrics` / :func:`footprint_metrics`
(:func:`arch_indices` for the arch rows).
Tolerance ranges come from the real data's spread and the gait literature
only (:func:`tolerance`, :data:`LITERATURE`, :data:`REAL_MARGIN`), never from
the simulator's output. The ``reference`` column of the table names the
source of every row's range.

Why the footprint-shape rows use a barefoot reference
-----------------------------------------------------
The Hu moments of the binary contact image (``hu1``, ``hu2`` at mid-stance,
``hu1_peak``, ``hu2_peak`` of the peak footprint) measure the footprint's
*shape*, and that depends on what the foot stands on. In a shoe the insole
fills the arch, so F-Scan's mid-stance footprint is one compact blob (Hu1
0.45-0.53 over its 5 stances). FootSee's user stands barefoot on a floor pad,
where the arch band is low or unloaded: at mid-stance the image is often a
heel blob and a forefoot blob (or, after an early heel-off, the forefoot
alone). On SpeedPP2DS the subject medians of mid-stance Hu1 run 0.25-1.23
(median of subjects 0.70; 7 of 10 subjects above F-Scan's largest stance
value 0.53, 2 above 1.2, where the in-shoe F-Scan tolerance stopped at 0.63).
F-Scan is therefore the wrong reference for these four rows: their tolerance
is the SpeedPP2DS range over subjects
(:data:`FOOTPRINT_SHAPE`, :func:`subject_medians`; the same
:func:`tolerance` rule, range +- :data:`REAL_MARGIN` of the median), and
F-Scan's in-shoe values stay in the table's ``fscan`` columns for comparison,
not as a tolerance. Every other row keeps F-Scan / MUN104 / the literature.

Pitch and rate of SpeedPP2DS. Its assumed 5.08 mm pitch equals the virtual
plate's (and F-Scan's), so the contact images are sampled alike; the trials
still go through the area-weighted :func:`footsee.resample.resample_grid`
onto the simulated plate's pitch (an exact identity at 5.08 mm, a real
regridding if another pitch is assumed). Hu moments of a binary image are
scale invariant up to sampling, so only the pixel count across the foot
matters, and it is the same here. The 500 Hz rate is kept: mid-stance is one
frame (frame ``T // 2`` of the stance, 2 ms from 50 % at 500 Hz vs 8 ms at the
simulation's 60 Hz) and the peak footprint a maximum over frames, neither of
which depends on the rate beyond that sampling of the instant. Hu1 and Hu2 are
invariant to mirroring, so which foot a SpeedPP2DS trial holds does not
matter. The pitch *assumption*, however, matters: were the sensels 5.08 mm
front-back x 7.62 mm across (length/width 1.9), the subject
medians of mid-stance Hu1 would be 0.28-0.93 instead (``pitch`` and
``to_pitch`` of :func:`speedpp2ds_stances` make that check one call).

The arch: arch index and Chippaux-Smirak index
----------------------------------------------
Hu moments describe a whole shape, and the barefoot range of subjects is so
wide (mid-stance Hu1 0.11..1.37) that those rows can barely fail and do not
tell a filled arch from an open one. Two published footprint indices measure
the arch itself, on the peak footprint (contact image of the peak-pressure
image, :data:`CONTACT_FRACTION`, toes excluded), both by
:func:`arch_indices`, which :func:`footprint_metrics` calls on its oriented
principal axis -- one function for F-Scan, SpeedPP2DS, MUN104 and the
simulation:

* ``arch_index`` (Cavanagh & Rodgers 1987, J Biomech 20:547): the footprint
  length without toes, between the tangents to the back of the heel and the
  front of the forefoot (perpendicular to the foot axis), in thirds;
  AI = midfoot-third contact area / area of all three thirds. Published:
  mean 0.230, SD 0.046 over 107 subjects; normal 0.21-0.26, high arch
  <= 0.21, flat >= 0.26.
* ``chippaux_smirak`` (CSI; e.g. Forriol & Pascual 1990, Foot Ankle 11:101):
  least contact width across the midfoot third / greatest across the
  forefoot third; 0 for a print interrupted at the arch; normal ~0.25-0.45.

Toes (cut off by hand in the paper) by a rule: along the axis, the widest
one-sensel band of the front half of the print is the metatarsal-head row,
and the toe line is the deepest valley of the contact-width profile in front
of it (the toe sulcus, or the empty band between ball and toe prints);
contact from there on is the toes (details, and the no-valley case, in
:func:`arch_indices`; known answers on footprints of rectangles in the
tests). The rule finds toes in 199 of the 200 SpeedPP2DS prints (toes 7-28 %
of the print's area) and in all 5 F-Scan ones (10-12 %).

The tolerance is the rule of the Hu rows: the range of the 10 SpeedPP2DS
subject medians +- :data:`REAL_MARGIN` of their median, clipped to the
indices' floor 0. Measured: subject medians AI 0.005-0.258 (median 0.14),
CSI 0-0.404 (6 of 10 subjects 0), so the tolerance is AI 0..0.286 and CSI
0..0.404. Its low side cannot fail -- two subjects' prints are nearly
interrupted at the arch (AI 0.005, 0.02), as healthy high-arched feet can be
(Wong et al. 2012, Physiother Can 64:280: AI 0.017-0.370 over 22 feet) --,
its high side can: a print whose midfoot is as wide as its forefoot (a flat
foot; AI 0.38, CSI 1 for the rectangles of the tests) fails both. The literature ranges
(:data:`ARCH_LITERATURE`) are a cross-check in the table's ``literature`` /
``in_literature`` columns, not a bound: Cavanagh & Rodgers' normal band
holds only 1 of the 10 barefoot subject medians (their ink prints of
standing subjects record any skin contact; these are pressure prints of
walking), and where the two disagree the bound is the real data's. The
barefoot values hardly depend on the analysis choices: with any non-zero
pressure as contact the subject medians of AI are 0.012-0.261, with sensels
assumed 7.62 mm across 0.005-0.257. F-Scan in-shoe (AI 0.24-0.25, CSI
0.33-0.35) lies inside the barefoot range (the subject with the fullest arch
has AI 0.26, CSI 0.40): at 5 % contact the insole's arch is not fuller than
a barefoot one, so these rows do not single it out either; it is shown for
comparison only.

Run ``python -m experiments.validate_pad`` (or the file) to write
``figures/pad_validation.csv`` and ``figures/pad_validation.png``.
"""

from __future__ import annotations

import csv
import sys
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

# The experiments folder is not a package on sys.path when run as a file.
_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

from footsee.paths import PROJECT_ROOT, shared_path  # noqa: E402
from footsee.pressure import PadSpec  # noqa: E402
from footsee.synth.pad_model import PadModelParams, foot_tracks, simulate_pad  # noqa: E402

FSCAN_LEFT = ("pressure", "footpress_fscan", "FrasP01L.asf")
#: SpeedPP2DS speed condition used as the barefoot reference (2 = "normal").
SPEEDPP2DS_CONDITION = 2
#: Pitch (metres) of the simulated virtual plate; real plates are regridded to it.
SIM_PITCH = 0.00508
MUN104_LEFT = ("pressure", "mun104_template", "MUN104L.csv")
BANDAI_WALK = ("mocap", "bandai", "dataset-1_walk_normal_001.bvh")

#: Contact: a sensel whose pressure exceeds this fraction of the stance's peak
#: pressure (unit-free; also above F-Scan's own noise threshold of ~18 kPa).
CONTACT_FRACTION = 0.05
#: A stance: consecutive frames whose total force exceeds this fraction of the
#: recording's peak force.
LOAD_FRACTION = 0.05
#: Regions along the foot's long axis, as fractions of foot length from the heel.
HEEL_END, MIDFOOT_END = 0.30, 0.60


# ---------------------------------------------------------------------------
# Metrics
# ---------------------------------------------------------------------------

def stance_runs(force: np.ndarray, fraction: float = LOAD_FRACTION, min_frames: int = 5) -> list[slice]:
    """Complete stance phases: runs of frames with force above ``fraction`` of the peak.

    Runs touching the first or last frame are incomplete and dropped.
    """
    f = np.asarray(force, dtype=float)
    on = f > fraction * f.max()
    runs, start = [], None
    for i, v in enumerate(np.append(on, False)):
        if v and start is None:
            start = i
        elif not v and start is not None:
            if start > 0 and i < f.size and i - start >= min_frames:
                runs.append(slice(start, i))
            start = None
    return runs


def _foot_axes(mask: np.ndarray, pitch: tuple[float, float]):
    """Centroid, unit major/minor axes (metres, (row, col) components) of a binary footprint."""
    r, c = np.nonzero(mask)
    pts = np.column_stack([r * pitch[0], c * pitch[1]])
    mu = pts.mean(axis=0)
    cov = np.cov((pts - mu).T)
    evals, evecs = np.linalg.eigh(cov)
    major = evecs[:, 1]
    minor = evecs[:, 0]
    return pts, mu, major, minor


#: Sub-sensel sampling of :func:`arch_indices`: each contact sensel is split
#: into ``ARCH_SUBSAMPLE x ARCH_SUBSAMPLE`` points, so the areas cut by the
#: thirds' lines (perpendicular to a foot axis that need not follow the grid)
#: and the along-axis width profile do not alias to whole sensels.
ARCH_SUBSAMPLE = 4
#: Noise floor of the toe rule of :func:`arch_indices`: a valley of the
#: along-axis width profile shallower than this fraction of the
#: metatarsal-head row's width is sampling noise, not the toe sulcus.
TOE_VALLEY_DEPTH = 0.05


def arch_indices(mask: np.ndarray, pitch: tuple[float, float], centre, axis, lines: bool = False) -> dict:
    """Cavanagh-Rodgers arch index and Chippaux-Smirak index of a binary footprint.

    Parameters
    ----------
    mask : (rows, cols) bool
        The footprint (contact image), toes included.
    pitch : (row, col) sensel pitch in metres.
    centre, axis : (2,) arrays in metres, (row, col) components
        A point on the foot's long axis and its unit direction, pointing from
        the heel to the toes (:func:`footprint_metrics` passes the principal
        axis of the footprint, oriented).
    lines : bool
        Also return ``"_lines"``: the along-axis positions (metres from
        ``centre``) of the heel tangent, the two thirds' lines, the front
        tangent and the toe line (NaN when no toes were cut), for plotting.

    Returns
    -------
    dict
        ``arch_index`` (AI), ``chippaux_smirak`` (CSI), ``toes_found``
        (bool), ``toe_fraction`` (the toes' share of the footprint's area) and
        ``length_no_toes`` (metres).

    Notes
    -----
    *Foot axis.* Cavanagh & Rodgers draw it from the centre of the heel to
    the tip of the second toe; here it is the given axis (the footprint's
    principal axis), and every line below is perpendicular to it.

    *Toes* (Cavanagh & Rodgers cut them off the print by hand). Automatic
    rule: along the axis, in bins one sensel long from the back of the heel,
    the contact width profile ``w`` (contact area of the bin / its length)
    is computed. The *metatarsal-head row* ``m`` is the widest bin of the
    front half of the footprint (the ball is the widest part of a foot).
    The *toe line* is the back edge of the deepest valley of ``w`` in front
    of ``m``: of the bin ``v > m`` maximising ``min(w[m], max(w[v+1:])) -
    w[v]`` (the narrowing between the ball and the widest toe contact in
    front of it; an empty band is a valley of width 0; the most posterior of
    equally deep bins). Contact from the toe line on is the toes (the
    narrowest band, the toes' base, included). When no valley
    is deeper than :data:`TOE_VALLEY_DEPTH` of ``w[m]`` (the width only
    tapers to the tip) nothing is cut and ``toes_found`` is False.

    *Arch index* (Cavanagh & Rodgers 1987, J Biomech 20:547): the footprint
    without toes, from the line tangent to the back of the heel to the line
    tangent to the front of the forefoot, is divided into equal thirds
    (C heel, B midfoot, A forefoot); ``AI = B / (A + B + C)`` with areas of
    contact.

    *Chippaux-Smirak index* (e.g. Forriol & Pascual 1990, Foot Ankle 11:101):
    the least contact width across the midfoot third over the greatest
    across the forefoot third, each over the one-sensel bins lying wholly in
    that third (0 when the print is interrupted at the arch).

    Both indices are ratios of areas or widths measured along and across the
    axis, so they do not depend on the foot's size, and scaling the image
    along or across an axis-aligned foot (another sensel pitch) leaves them
    unchanged up to sampling.
    """
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2 or not mask.any():
        raise ValueError(f"arch_indices: need a non-empty 2-D footprint, got shape {mask.shape} "
                         f"with {int(mask.sum())} contact sensels")
    n = ARCH_SUBSAMPLE
    pr, pc = float(pitch[0]), float(pitch[1])
    off = (np.arange(n) + 0.5) / n - 0.5
    r, c = np.nonzero(mask)
    rr = np.broadcast_to((r[:, None, None] + off[None, :, None]) * pr, (r.size, n, n))
    cc = np.broadcast_to((c[:, None, None] + off[None, None, :]) * pc, (r.size, n, n))
    pts = np.column_stack([rr.ravel(), cc.ravel()])
    centre = np.asarray(centre, dtype=float)
    a = (pts - centre) @ np.asarray(axis, dtype=float)
    area = pr * pc / n ** 2  # of one sub-sample point
    h = max(pr, pc)  # bin length along the axis: one (the longer) sensel side
    half = 0.5 * h / n  # half a sub-sample's extent along the axis
    rear = a.min() - half
    s = a - rear  # from the tangent to the back of the heel
    nb = int(np.ceil((s.max() + half) / h - 1e-9))
    k = np.minimum((s / h).astype(int), nb - 1)
    w = np.bincount(k, minlength=nb) * area / h
    bin_mid = (np.arange(nb) + 0.5) * h
    front = np.nonzero(bin_mid >= 0.5 * nb * h)[0]
    mth = int(front[np.argmax(w[front])])
    cut = np.inf
    if mth < nb - 2:
        ahead = np.maximum.accumulate(w[::-1])[::-1]  # ahead[i] = max(w[i:])
        v = np.arange(mth + 1, nb - 1)
        depth = np.minimum(w[mth], ahead[v + 1]) - w[v]
        j = int(np.argmax(depth))
        if depth[j] >= TOE_VALLEY_DEPTH * w[mth]:
            cut = v[j] * h  # the valley's back edge: the sulcus band goes with the toes
    keep = s < cut
    sk = s[keep]
    length = sk.max() + half  # to the tangent to the front of the forefoot
    third = np.minimum((3.0 * sk / length).astype(int), 2)
    counts = np.bincount(third, minlength=3)
    wk = np.bincount(k[keep], minlength=nb) * area / h
    lo, hi = np.arange(nb) * h, (np.arange(nb) + 1) * h
    eps = 1e-9 * h
    mid = (lo >= length / 3 - eps) & (hi <= 2 * length / 3 + eps)
    fore = (lo >= 2 * length / 3 - eps) & (hi <= length + eps)
    csi = wk[mid].min() / wk[fore].max() if mid.any() and fore.any() and wk[fore].max() > 0 else np.nan
    out = {
        "arch_index": float(counts[1] / counts.sum()),
        "chippaux_smirak": float(csi),
        "toes_found": bool(np.isfinite(cut)),
        "toe_fraction": float(1.0 - keep.mean()),
        "length_no_toes": float(length),
    }
    if lines:
        out["_lines"] = rear + np.array([0.0, length / 3, 2 * length / 3, length, cut if np.isfinite(cut) else np.nan])
    return out


def footprint_metrics(peak: np.ndarray, pitch: tuple[float, float], heel_hint=None) -> dict:
    """Unit-free metrics of a peak-pressure (max over stance) footprint.

    ``peak`` ``(rows, cols)``; ``heel_hint`` a (row, col) point nearer the heel
    (default: the end with the lower row number is the toes, as in the
    project's convention).

    Returns ``length``, ``width`` (m, extents along/across the principal
    axis), ``area_ratio`` (contact area / (length x width)), the regional
    peaks ``heel_peak``, ``midfoot_peak``, ``forefoot_peak`` relative to the
    overall peak, ``midfoot_heel_ratio``, ``rank_ok`` (heel and forefoot
    peaks both above the midfoot's), ``hu1_peak``/``hu2_peak`` (Hu moments of
    the binary footprint), plus the axis for :func:`stance_metrics`.
    """
    p = np.nan_to_num(np.asarray(peak, dtype=float))
    mask = p > CONTACT_FRACTION * p.max()
    pts, mu, major, minor = _foot_axes(mask, pitch)
    along = (pts - mu) @ major
    if heel_hint is None:
        heel_hint = np.array([pts[:, 0].max(), mu[1]])  # highest row = back of the foot
    hint = np.asarray(heel_hint, dtype=float) - mu
    if hint @ major > 0:  # make "along" increase from the heel to the toes
        major = -major
        along = -along
    across = (pts - mu) @ minor
    a0, a1 = along.min() - 0.5 * pitch[0], along.max() + 0.5 * pitch[0]
    length = a1 - a0
    width = across.max() - across.min() + pitch[1]
    xi = (along - a0) / length
    vals = p[mask]
    regions = {
        "heel": xi < HEEL_END,
        "midfoot": (xi >= HEEL_END) & (xi < MIDFOOT_END),
        "forefoot": xi >= MIDFOOT_END,
    }
    pk = {k: float(vals[m].max()) if m.any() else 0.0 for k, m in regions.items()}
    top = float(vals.max())
    hu = hu_binary(mask)
    arch = arch_indices(mask, pitch, mu, major)
    return {
        "length": float(length),
        "width": float(width),
        "area_ratio": float(mask.sum() * pitch[0] * pitch[1] / (length * width)),
        "heel_peak": pk["heel"] / top,
        "midfoot_peak": pk["midfoot"] / top,
        "forefoot_peak": pk["forefoot"] / top,
        "midfoot_heel_ratio": pk["midfoot"] / pk["heel"] if pk["heel"] > 0 else np.nan,
        "rank_ok": float(pk["heel"] > pk["midfoot"] and pk["forefoot"] > pk["midfoot"]),
        "hu1_peak": float(hu[0]),
        "hu2_peak": float(hu[1]),
        **arch,
        "_axis": (mu, major, minor, a0, length),
    }


def along_profile(peak: np.ndarray, pitch: tuple[float, float], bins: int = 40) -> np.ndarray:
    """Peak-normalised profile along the foot: max pressure per length bin, heel (0) to toe (1)."""
    p = np.nan_to_num(np.asarray(peak, dtype=float))
    fm = footprint_metrics(p, pitch)
    mu, major, _, a0, length = fm["_axis"]
    r, c = np.indices(p.shape)
    pts = np.column_stack([r.ravel() * pitch[0], c.ravel() * pitch[1]])
    xi = ((pts - mu) @ major - a0) / length
    k = np.clip((xi * bins).astype(int), -1, bins)
    v = p.ravel()
    prof = np.zeros(bins)
    for b in range(bins):
        sel = k == b
        prof[b] = v[sel].max() if sel.any() else 0.0
    return prof / max(prof.max(), 1e-12)


def profile_correlation(peak: np.ndarray, pitch, reference: np.ndarray, ref_pitch) -> float:
    """Pearson r of two footprints' along-foot peak profiles (unit- and length-free)."""
    a = along_profile(peak, pitch)
    b = along_profile(reference, ref_pitch)
    return float(np.corrcoef(a, b)[0, 1])


def hu_binary(mask: np.ndarray) -> np.ndarray:
    """Hu moments 1..7 of a binary image (square pixels; scale and rotation invariant)."""
    from skimage.measure import moments_central, moments_hu, moments_normalized
    img = mask.astype(float)
    return moments_hu(moments_normalized(moments_central(img, order=3), order=3))


def stance_metrics(values: np.ndarray, pitch: tuple[float, float], rate: float) -> dict:
    """Unit-free metrics of one stance phase of one foot.

    ``values`` ``(T, rows, cols)`` pressure in any unit (NaN = outside the
    sensor), the stance's loaded frames only. Returns
    :func:`footprint_metrics` of the peak image plus

    * ``stance_s``: duration (frames / rate);
    * ``cop_start``, ``cop_end``: COP along the foot (fraction of length from
      the heel) in the first and last frame;
    * ``cop_mid_time``: share of stance when the COP first passes mid-foot (0.5);
    * force curve ``F(t)`` (sum of pressure): ``peak1_time``, ``valley_time``,
      ``peak2_time`` (% of stance; peaks are the maxima of the first and
      second half, the valley the minimum between them) and
      ``valley_peak_ratio`` (valley / mean of the two peaks);
    * ``hu1``, ``hu2``: Hu moments of the binary contact image at mid-stance.
    """
    v = np.nan_to_num(np.asarray(values, dtype=float))
    T = v.shape[0]
    peak = v.max(axis=0)
    F = v.sum(axis=(1, 2))
    # heel hint: the COP of the first loaded frames (initial contact is at the heel)
    rr, cc = np.indices(peak.shape)
    w0 = v[: max(1, T // 10)].sum(axis=0)
    hint = np.array([(w0 * rr).sum() / w0.sum() * pitch[0], (w0 * cc).sum() / w0.sum() * pitch[1]])
    fm = footprint_metrics(peak, pitch, heel_hint=hint)
    mu, major, minor, a0, length = fm.pop("_axis")
    cr = (v * rr).sum(axis=(1, 2)) / np.where(F > 0, F, 1.0) * pitch[0]
    ccol = (v * cc).sum(axis=(1, 2)) / np.where(F > 0, F, 1.0) * pitch[1]
    xi = ((np.column_stack([cr, ccol]) - mu) @ major - a0) / length
    t = (np.arange(T) + 0.5) / T  # frame centres as a share of stance
    passed = np.nonzero(xi >= 0.5)[0]
    half = T // 2
    i1 = int(np.argmax(F[:half]))
    i2 = half + int(np.argmax(F[half:]))
    iv = i1 + int(np.argmin(F[i1:i2 + 1]))
    mid = v[T // 2]
    hu = hu_binary(mid > CONTACT_FRACTION * peak.max())
    fm.update({
        "stance_s": T / rate,
        "cop_start": float(xi[0]),
        "cop_end": float(xi[-1]),
        "cop_mid_time": float(t[passed[0]]) if passed.size else np.nan,
        "peak1_time": float(100 * t[i1]),
        "valley_time": float(100 * t[iv]),
        "peak2_time": float(100 * t[i2]),
        "valley_peak_ratio": float(F[iv] / (0.5 * (F[i1] + F[i2]))),
        "hu1": float(hu[0]),
        "hu2": float(hu[1]),
    })
    return fm


# ---------------------------------------------------------------------------
# Real and simulated stances
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Stances:
    """Stance phases of one source: ``(T, rows, cols)`` arrays with a pitch and rate.

    ``groups`` optionally names the subject of each stance (same length as
    ``stances``) for sources with several subjects (SpeedPP2DS).
    """

    name: str
    stances: tuple
    pitch: tuple[float, float]
    rate: float
    groups: tuple = ()

    def __post_init__(self) -> None:
        if self.groups and len(self.groups) != len(self.stances):
            raise ValueError(f"{self.name}: {len(self.groups)} groups for {len(self.stances)} stances")

    @cached_property
    def _metrics(self) -> tuple:
        return tuple(stance_metrics(s, self.pitch, self.rate) for s in self.stances)

    def metrics(self) -> list[dict]:
        """:func:`stance_metrics` of every stance (computed once; fresh dicts each call)."""
        return [dict(m) for m in self._metrics]


def plate_stance(values: np.ndarray) -> np.ndarray:
    """The stance phase of a floor-plate trial holding one foot contact.

    A plate trial (SpeedPP2DS) starts and ends with the contact itself, unlike
    a continuous in-shoe recording, so it is framed by one unloaded frame on
    each side before :func:`stance_runs` (which drops runs touching the ends)
    applies the same :data:`LOAD_FRACTION` rule as for F-Scan and the
    simulation. Returns the longest run's frames.

    Raises
    ------
    ValueError
        If the trial holds no stance (no run of at least 5 loaded frames).
    """
    v = np.nan_to_num(np.asarray(values, dtype=float))
    z = np.zeros((1,) + v.shape[1:])
    framed = np.concatenate([z, v, z])
    runs = stance_runs(framed.sum(axis=(1, 2)))
    if not runs:
        raise ValueError(f"no stance phase in a plate trial of shape {v.shape}")
    return framed[max(runs, key=lambda r: r.stop - r.start)]


def speedpp2ds_stances(subjects=range(10), condition: int = SPEEDPP2DS_CONDITION,
                       pitch=None, to_pitch: float = SIM_PITCH) -> Stances:
    """Barefoot stances of SpeedPP2DS (jiku-data): every trial of ``condition`` of each subject.

    Each trial (:func:`footsee.io.jiku.read_speedpp2ds`, 500 Hz, rows toes
    first) is taken to have sensels of ``pitch`` (metres, a scalar or
    ``(row, col)``; default the reader's assumed 5.08 mm square), regridded
    area-weighted (:func:`footsee.resample.resample_grid`) onto square
    sensels of ``to_pitch`` (default the simulated plate's; an exact identity
    when the pitches agree) and cut to its stance with :func:`plate_stance`.
    ``groups`` holds the subject of each stance. The rate is kept (see the
    module docstring).

    Raises
    ------
    footsee.errors.FootSeeError
        If jiku-data (with PyTables) is not installed.
    """
    from footsee.io.jiku import SPEEDPP2DS_PITCH, read_speedpp2ds, speedpp2ds_trials
    from footsee.resample import resample_grid
    src = np.broadcast_to(np.asarray(SPEEDPP2DS_PITCH if pitch is None else pitch, dtype=float), (2,))
    out, groups, rate = [], [], None
    for subj in subjects:
        for info in speedpp2ds_trials(subj):
            if info["condition"] != condition:
                continue
            f = read_speedpp2ds(subj, info["trial"])
            rate = f.rate
            v = resample_grid(f.values, (float(src[0]), float(src[1])), to_pitch)
            out.append(plate_stance(v))
            groups.append(int(subj))
    if not out:
        raise ValueError(f"SpeedPP2DS: no trial of condition {condition} for subjects {list(subjects)}")
    return Stances(f"SpeedPP2DS barefoot (real, condition {condition})", tuple(out), (to_pitch, to_pitch),
                   float(rate), tuple(groups))


def subject_medians(metrics: list[dict], groups, key: str) -> dict:
    """Median of ``key`` over each subject's stances: ``{subject: median}`` (NaNs ignored)."""
    by = {}
    for m, g in zip(metrics, groups):
        if key in m and np.isfinite(m[key]):
            by.setdefault(g, []).append(float(m[key]))
    return {g: float(np.median(v)) for g, v in sorted(by.items())}


def fscan_stances(path=None) -> Stances:
    """The complete stance phases of the F-Scan left recording."""
    from footsee.io.tekscan import read_tekscan
    f = read_tekscan(path or shared_path(*FSCAN_LEFT))
    v = f.loaded()
    runs = stance_runs(v.sum(axis=(1, 2)))
    return Stances("F-Scan left (real)", tuple(v[r] for r in runs), (f.row_pitch, f.col_pitch), f.rate)


def mun104_peak(path=None):
    """MUN104 left template (toes first) and its assumed pitch."""
    from footsee.io.plantar import read_mun104
    f = read_mun104(path or shared_path(*MUN104_LEFT))
    return f.values[0], (f.row_pitch, f.col_pitch)


def walk_motion(path=None):
    """The Bandai walk retargeted to the common skeleton, at 60 Hz."""
    from footsee.io.bvh import read_bvh
    from footsee.retarget import to_common
    m = to_common(read_bvh(path or shared_path(*BANDAI_WALK)))
    return m.resample(60.0)


def simulated_stances(motion=None, pitch: float = SIM_PITCH, params: PadModelParams | None = None,
                      seed: int = 0, margin_s: float = 0.4) -> Stances:
    """Stance phases of both feet of a walk, each on a virtual plate under the foot.

    The take is placed once (:func:`~footsee.synth.pad_model.estimate_placement`);
    for each stance (a foot's heel or ball site within 2 cm of the floor for
    at least 0.3 s) a 64 x 32 plate of ``pitch`` at the motion's rate is
    centred on the foot's mean heel-toe midpoint and the motion around the
    stance (``margin_s`` either side) is simulated on it. Right-foot stances
    are mirrored (columns reversed) to compare with a left foot.
    """
    params = params or PadModelParams()
    motion = motion if motion is not None else walk_motion()
    _, S, A, placement = foot_tracks(motion, None, PadSpec(), params)
    low = S[:, :, :2, 1].min(axis=2) < 0.02  # (T, 2): heel or ball near the floor
    out = []
    rate = motion.rate
    m = int(round(margin_s * rate))
    for f in (0, 1):
        for r in stance_runs(low[:, f].astype(float), 0.5, int(0.3 * rate)):
            a, b = max(0, r.start - m), min(motion.n_frames, r.stop + m)
            centre = 0.5 * (S[r, f, 0] + S[r, f, 2]).mean(axis=0)
            spec = PadSpec(rows=64, cols=32, pitch=pitch, rate=rate, x0=float(centre[0]),
                           z0=float(centre[2]), saturation_kpa=1500.0, threshold_kpa=2.0,
                           name="virtual plate")
            sim = simulate_pad(motion[a:b], spec, params, rng=seed + len(out), placement=placement)
            kpa = sim.pressure.kpa()
            # keep only this foot's pressure (the other may step onto the plate)
            kpa = np.where(sim.foot_labels == f + 1, kpa, 0.0)
            runs = stance_runs(kpa.sum(axis=(1, 2)))
            if not runs:
                continue
            st = kpa[max(runs, key=lambda s: s.stop - s.start)]
            out.append(st[:, :, ::-1] if f == 1 else st)
    return Stances("simulated (Bandai walk)", tuple(out), (pitch, pitch), rate)


# ---------------------------------------------------------------------------
# The table
# ---------------------------------------------------------------------------

#: Literature ranges (low, high, source) where the gait literature gives one;
#: the tolerance of a metric is the union of its literature range and the real
#: data's range widened by :data:`REAL_MARGIN` (see :func:`tolerance`).
LITERATURE = {
    "stance_s": (0.55, 0.85, "Perry & Burnfield 2010: stance ~60 % of a 0.95-1.3 s cycle at free speed"),
    "cop_start": (0.0, 0.20, "initial contact on the posterior heel"),
    "cop_end": (0.70, 1.0, "toe-off under the hallux / first metatarsal head"),
    "peak1_time": (15.0, 35.0, "Winter 2009 / Perry & Burnfield 2010: loading-response peak"),
    "valley_time": (40.0, 60.0, "Winter 2009 / Perry & Burnfield 2010: mid-stance valley"),
    "peak2_time": (65.0, 85.0, "Winter 2009 / Perry & Burnfield 2010: push-off peak"),
    "valley_peak_ratio": (0.60, 0.90, "Winter 2009: valley ~0.7-0.8 BW vs peaks ~1.1-1.25 BW; "
                                      "deeper at faster speeds"),
    "rank_ok": (1.0, 1.0, "heel and forefoot peaks above the midfoot's"),
}
#: Widening of the real data's range: +- this fraction of the real median (one
#: F-Scan subject; inter-subject CVs of plantar-pressure and GRF metrics are
#: ~10-30 %).
REAL_MARGIN = 0.20

#: (metric, real sources of its tolerance) in table order: "fscan", "mun104"
#: or both, or "speedpp2ds" (the barefoot subjects' medians) for
#: :data:`FOOTPRINT_SHAPE`.
METRICS = (
    ("stance_s", ("fscan",)),
    ("area_ratio", ("fscan", "mun104")),
    ("heel_peak", ("fscan", "mun104")),
    ("midfoot_peak", ("fscan", "mun104")),
    ("forefoot_peak", ("fscan", "mun104")),
    ("midfoot_heel_ratio", ("fscan", "mun104")),
    ("rank_ok", ("fscan", "mun104")),
    ("cop_start", ("fscan",)),
    ("cop_end", ("fscan",)),
    ("cop_mid_time", ("fscan",)),
    ("peak1_time", ("fscan",)),
    ("valley_time", ("fscan",)),
    ("peak2_time", ("fscan",)),
    ("valley_peak_ratio", ("fscan",)),
    ("hu1", ("speedpp2ds",)),
    ("hu2", ("speedpp2ds",)),
    ("hu1_peak", ("speedpp2ds",)),
    ("hu2_peak", ("speedpp2ds",)),
    ("arch_index", ("speedpp2ds",)),
    ("chippaux_smirak", ("speedpp2ds",)),
    ("profile_r_mun104", ("fscan",)),
)
#: The footprint-shape metrics (Hu moments of the binary contact image): their
#: tolerance is the barefoot SpeedPP2DS range over subjects, not the in-shoe
#: F-Scan one (module docstring). MUN104 (a 104-subject *mean* image, whose
#: binary footprint is no real foot's) is shown for comparison only.
FOOTPRINT_SHAPE = ("hu1", "hu2", "hu1_peak", "hu2_peak")
#: The arch metrics of the peak footprint (:func:`arch_indices`): their
#: tolerance is the barefoot SpeedPP2DS range over subjects too; the
#: literature ranges of :data:`ARCH_LITERATURE` are a cross-check shown in the
#: table (``literature``, ``in_literature``), not part of the tolerance.
ARCH_METRICS = ("arch_index", "chippaux_smirak")
#: Metrics whose tolerance is the barefoot reference (SpeedPP2DS subject medians).
BAREFOOT_METRICS = FOOTPRINT_SHAPE + ARCH_METRICS
#: Published ranges of the arch metrics (low, high, source), for comparison
#: only: they come from ink / photo footprints of standing subjects, whose
#: contact is any touch of the skin, not a pressure above a fraction of the
#: peak, so they need not hold for pressure-plate footprints of walking.
ARCH_LITERATURE = {
    "arch_index": (0.21, 0.26, "Cavanagh & Rodgers 1987 (J Biomech 20:547), 107 subjects: mean 0.230, "
                               "SD 0.046; normal 0.21-0.26, high arch <= 0.21, flat >= 0.26"),
    "chippaux_smirak": (0.25, 0.45, "Forriol & Pascual 1990 (Foot Ankle 11:101): normal ~0.25-0.45"),
}
#: Names of the real sources in the table's ``reference`` column.
SOURCE_NAMES = {"fscan": "F-Scan", "mun104": "MUN104", "speedpp2ds": "SpeedPP2DS barefoot"}


def tolerance(metric: str, real_values) -> tuple[float, float, str]:
    """The accepted range of a metric from the real values and the literature.

    ``[min(real) - m, max(real) + m]`` with ``m = REAL_MARGIN * |median(real)|``,
    united with the literature range where one exists (``rank_ok`` must be 1).
    Ratios bounded by definition are clipped to their domain: ``profile_r``
    to at most 1, the :data:`ARCH_METRICS` to ``[0, 1]``, Hu 1 and Hu 2 to
    at least 0 (which changes no verdict; it shows that a bound is the
    domain's, not the data's).
    """
    v = np.asarray([x for x in real_values if np.isfinite(x)], dtype=float)
    if metric == "rank_ok":
        return 1.0, 1.0, LITERATURE["rank_ok"][2]
    m = REAL_MARGIN * abs(float(np.median(v)))
    lo, hi = float(v.min() - m), float(v.max() + m)
    if metric.startswith("profile_r"):
        hi = 1.0
    if metric in ARCH_METRICS:
        lo, hi = max(lo, 0.0), min(hi, 1.0)
    if metric.startswith("hu"):  # Hu 1 and Hu 2 are never negative
        lo = max(lo, 0.0)
    basis = f"real range +- {REAL_MARGIN:.0%} of median"
    if metric in LITERATURE:
        a, b, src = LITERATURE[metric]
        lo, hi = min(lo, a), max(hi, b)
        basis += f"; {src}"
    return lo, hi, basis


def _summary(rows: list[dict], key: str) -> float:
    vals = np.array([r[key] for r in rows if key in r and np.isfinite(r[key])], dtype=float)
    return float(np.median(vals)) if vals.size else np.nan


def reference_name(metric: str, sources) -> str:
    """The ``reference`` column: the sources of a metric's tolerance range."""
    if metric == "rank_ok":  # the literature rule alone, whatever the data
        return "literature: " + LITERATURE["rank_ok"][2]
    names = [SOURCE_NAMES[s] for s in sources]
    if metric in LITERATURE:
        names.append("literature: " + LITERATURE[metric][2].split(":")[0])
    ref = " + ".join(names)
    if metric in ARCH_LITERATURE:
        ref += " (cross-check, not a bound: " + ARCH_LITERATURE[metric][2].split(" (")[0] + ")"
    return ref


def _range(v) -> str:
    v = np.asarray([x for x in v if np.isfinite(x)], dtype=float)
    return f"{v.min():.3g}..{v.max():.3g}" if v.size else ""


def validation_rows(real: Stances | None = None, sim: Stances | None = None, mun104=None,
                    barefoot: Stances | None = None) -> list[dict]:
    """One row per metric: its reference, the real values, the simulated ones, tolerance, pass.

    A metric passes when the simulated median lies in its tolerance range
    (:func:`tolerance`, computed from the real data and the literature only).
    Columns: ``reference`` (the sources of the range), ``fscan`` /
    ``fscan_range`` (F-Scan in-shoe median and range over its stances; for
    the footprint-shape rows for comparison only, not a tolerance),
    ``mun104``, ``barefoot`` / ``barefoot_range`` (SpeedPP2DS: median and
    range of the subject medians; footprint-shape rows only), ``simulated`` /
    ``sim_range``, ``tolerance``, ``pass``, ``basis`` and the counts.

    Without ``barefoot`` (jiku-data not installed) the footprint-shape rows
    get no tolerance (``tolerance`` and ``pass`` empty) rather than falling
    back to the in-shoe reference.
    """
    real = real or fscan_stances()
    sim = sim or simulated_stances()
    rm = real.metrics()
    sm = sim.metrics()
    bm = barefoot.metrics() if barefoot is not None else []
    mm = {}
    if mun104 is not None:
        img, pitch = mun104
        mm = footprint_metrics(img, pitch)
        mm.pop("_axis")
        # the along-foot peak profile of each stance against MUN104's
        for src, ms in ((real, rm), (sim, sm)):
            for st, m in zip(src.stances, ms):
                m["profile_r_mun104"] = profile_correlation(np.nan_to_num(st).max(axis=0), src.pitch, img, pitch)
    metrics = [(k, srcs) for k, srcs in METRICS if k in rm[0]]
    n_subj = len(set(barefoot.groups)) if barefoot is not None else 0
    rows = []
    for k, sources in metrics:
        fs = [r[k] for r in rm]
        sv = [r[k] for r in sm]
        s_med = _summary(sm, k)
        bf = []
        if barefoot is not None and "speedpp2ds" in sources:
            bf = list(subject_medians(bm, barefoot.groups, k).values())
        rv = []
        if "fscan" in sources:
            rv += fs
        if "mun104" in sources and k in mm:
            rv += [mm[k]]
        if "speedpp2ds" in sources:
            rv += bf
        if rv:
            lo, hi, basis = tolerance(k, rv)
            tol, ok = f"{lo:.3g}..{hi:.3g}", bool(lo - 1e-12 <= s_med <= hi + 1e-12)
        else:
            tol, ok, basis = "", "", "no reference: SpeedPP2DS (jiku-data) not installed"
        if "speedpp2ds" in sources and bf:
            basis = (f"range of the {n_subj} SpeedPP2DS barefoot subject medians ({len(bm)} stances, "
                     f"condition {SPEEDPP2DS_CONDITION}) +- {REAL_MARGIN:.0%} of median")
            if k in ARCH_METRICS:
                basis += _arch_basis(k, bf, lo, s_med)
            basis += "; F-Scan in-shoe values for comparison, not a tolerance"
        lit, in_lit = "", ""
        if k in ARCH_LITERATURE:
            a, b, _ = ARCH_LITERATURE[k]
            lit, in_lit = f"{a:.3g}..{b:.3g}", bool(a <= s_med <= b)
        rows.append({
            "metric": k,
            "reference": reference_name(k, sources),
            "fscan": round(float(np.median(fs)), 4),
            "fscan_range": _range(fs),
            "mun104": round(float(mm[k]), 4) if k in mm else "",
            "barefoot": round(float(np.median(bf)), 4) if bf else "",
            "barefoot_range": _range(bf),
            "simulated": round(s_med, 4),
            "sim_range": _range(sv),
            "tolerance": tol,
            "pass": ok,
            "literature": lit,
            "in_literature": in_lit,
            "basis": basis,
            "n_fscan": len(rm),
            "n_barefoot": f"{n_subj} subjects / {len(bm)} stances" if bf else "",
            "n_sim": len(sm),
        })
    return rows


def _arch_basis(metric: str, subject_values, lo: float, sim_value: float) -> str:
    """The ``basis`` note of an arch row: the domain clip and the literature cross-check."""
    a, b, src = ARCH_LITERATURE[metric]
    v = np.asarray(subject_values, dtype=float)
    note = ""
    if lo <= 0.0:
        note += (f", clipped to the index's floor 0 (lowest subject median {v.min():.3g}: a print "
                 "interrupted at the arch), so only a too full arch can fail")
    inside = int(((v >= a) & (v <= b)).sum())
    note += (f"; literature cross-check, not a bound: {src.split(' (')[0]} normal {a:.3g}-{b:.3g} holds "
             f"{inside} of {v.size} subject medians")
    if inside < v.size:
        note += " (where the two disagree the bound is the real data's)"
    note += f" and {'holds' if a <= sim_value <= b else 'does not hold'} the simulated median"
    return note


def write_csv(rows: list[dict], path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return path


def _representative(src: Stances, key: str = "hu1") -> np.ndarray:
    """The stance of ``src`` whose ``key`` is nearest the median over its stances."""
    v = np.array([m[key] for m in src.metrics()])
    return src.stances[int(np.argmin(np.abs(v - np.median(v))))]


def _heel_hint(st: np.ndarray, pitch) -> np.ndarray:
    """The COP of a stance's first loaded tenth (as :func:`stance_metrics` orients the foot)."""
    w0 = st[: max(1, st.shape[0] // 10)].sum(axis=0)
    rr, cc = np.indices(w0.shape)
    return np.array([(w0 * rr).sum() / w0.sum() * pitch[0], (w0 * cc).sum() / w0.sum() * pitch[1]])


def _draw_arch(ax, st: np.ndarray, pitch) -> tuple[float, float]:
    """The peak footprint of a stance with the arch index's lines; returns (AI, CSI)."""
    peak = st.max(axis=0)
    fm = footprint_metrics(peak, pitch, heel_hint=_heel_hint(st, pitch))
    mu, major, minor = fm["_axis"][:3]
    mask = peak > CONTACT_FRACTION * peak.max()
    ar = arch_indices(mask, pitch, mu, major, lines=True)
    h, w = peak.shape
    ext = (0, w * pitch[1] * 100, h * pitch[0] * 100, 0)
    ax.imshow(np.ma.masked_where(~mask, peak / peak.max()), cmap="viridis", vmin=0, vmax=1, extent=ext,
              interpolation="nearest")
    half = 0.6 * max(h * pitch[0], w * pitch[1])
    for i, s in enumerate(ar["_lines"]):
        if not np.isfinite(s):
            continue
        p0 = mu + s * major
        ends = np.array([p0 - half * minor, p0 + half * minor]) + 0.5 * np.array(pitch)  # sensel centres
        ax.plot(ends[:, 1] * 100, ends[:, 0] * 100, color="red" if i == 4 else "0.25",
                lw=0.9, ls="--" if i == 4 else "-")
    ax.set_xlim(ext[0], ext[1])
    ax.set_ylim(ext[2], ext[3])
    return ar["arch_index"], ar["chippaux_smirak"]


def write_png(real: Stances, sim: Stances, path: Path, barefoot: Stances | None = None) -> Path:
    """Real F-Scan (in-shoe), SpeedPP2DS (barefoot) and simulated footprints side by side.

    Top row: mid-stance frames (the Hu rows). Bottom row: peak footprints
    with the arch index's lines (grey: heel and front tangents and the
    thirds; red dashed: the toe line). The F-Scan and simulated panels show
    each source's first stance; the SpeedPP2DS panels the stance whose
    mid-stance Hu1 (top) or arch index (bottom) is nearest the median.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    panels = [(real, real.stances[0], real.stances[0], "real F-Scan\n(in-shoe)")]
    if barefoot is not None:
        panels.append((barefoot, _representative(barefoot), _representative(barefoot, "arch_index"),
                       "real SpeedPP2DS\n(barefoot plate)"))
    panels.append((sim, sim.stances[0], sim.stances[0], "simulated\n(Bandai walk)"))
    fig, axes = plt.subplots(2, len(panels), figsize=(2.1 * len(panels), 7.6), dpi=100, squeeze=False)
    for j, (src, st, st_arch, title) in enumerate(panels):
        ax = axes[0, j]
        st = np.nan_to_num(st)
        fr = st[st.shape[0] // 2] / max(st.max(), 1e-9)
        hu = hu_binary(fr > CONTACT_FRACTION)
        h, w = fr.shape
        im = ax.imshow(np.ma.masked_where(fr <= CONTACT_FRACTION, fr), cmap="viridis", vmin=0, vmax=1,
                       extent=(0, w * src.pitch[1] * 100, h * src.pitch[0] * 100, 0), interpolation="nearest")
        ax.set_title(f"{title}\nthis mid-stance: Hu1 {hu[0]:.2f}", fontsize=8)
        ai, csi = _draw_arch(axes[1, j], np.nan_to_num(st_arch), src.pitch)
        axes[1, j].set_title(f"peak footprint\narch index {ai:.2f}, CSI {csi:.2f}", fontsize=8)
        for a in axes[:, j]:
            a.set_xlabel("cm", fontsize=7)
            a.tick_params(labelsize=6)
            a.set_aspect("equal")
    fig.suptitle("contact > 5 % of the stance's peak, peak-normalised; Hu1 of the stance shown "
                 "(figures/pad_validation.csv gives the medians over stances)", fontsize=7)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    cax = fig.add_axes([0.3, 0.02, 0.4, 0.012])
    cb = fig.colorbar(im, cax=cax, orientation="horizontal")
    cb.set_label("pressure / the stance's peak", fontsize=7)
    cb.ax.tick_params(labelsize=6)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    from footsee.io.jiku import jiku_available
    real = fscan_stances()
    sim = simulated_stances()
    try:
        mun = mun104_peak()
    except FileNotFoundError:
        mun = None
    barefoot = speedpp2ds_stances() if jiku_available() else None
    if barefoot is None:
        print("jiku-data not installed: the footprint-shape rows get no (barefoot) tolerance")
    rows = validation_rows(real, sim, mun, barefoot)
    out = PROJECT_ROOT / "figures"
    write_csv(rows, out / "pad_validation.csv")
    write_png(real, sim, out / "pad_validation.png", barefoot)
    w = max(len(r["metric"]) for r in rows)
    for r in rows:
        ref = f"barefoot {r['barefoot']!s:>7} ({r['barefoot_range']:>11})" if r["barefoot"] != "" else " " * 30
        verdict = {True: "PASS", False: "FAIL", "": "n/a"}[r["pass"]]
        print(f"{r['metric']:<{w}}  F-Scan {r['fscan']!s:>8} ({r['fscan_range']:>11})  mun104 {r['mun104']!s:>7}  "
              f"{ref}  sim {r['simulated']!s:>8} ({r['sim_range']:>11})  tol {r['tolerance']:>11}  "
              f"{verdict}  [{r['reference']}]")
        if r["literature"]:
            print(f"{'':<{w}}  literature cross-check {r['literature']}: simulated "
                  f"{'inside' if r['in_literature'] else 'outside'}")
    print(f"wrote {out / 'pad_validation.csv'} and {out / 'pad_validation.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
