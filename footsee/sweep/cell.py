"""One cell of a sweep: a pure function of (setting, fold) that returns the row it scores.

The files are read once per process (:func:`_load`, memoized on the path):
a Dask worker running many cells of one protocol reads each database and
session once. A setting on another pad re-simulates the takes under the same
motions (:func:`footsee.reporting.sweeps.resimulate`, memoized per pad); the
recognizer's frame counts stay as the setting gives them (the latency is
``(k + 2) / pad_rate``), the normalization's calibration is scaled to 1 s.
"""

from __future__ import annotations

import time
from functools import lru_cache

from .grid import Setting

__all__ = ["run_cell", "run_cells", "recognition_params"]


@lru_cache(maxsize=16)
def _load(path: str):
    from ..database import load_database

    return load_database(path)


@lru_cache(maxsize=8)
def _on_pad(path: str, pitch_mm: float, pad_rate: float):
    db = _load(path)
    if abs(pitch_mm - 12.7) < 1e-9 and abs(pad_rate - 12.0) < 1e-9:
        return db
    from ..reporting.sweeps import pad_spec, resimulate

    return resimulate(db, pad_spec(pitch_mm / 1000.0, pad_rate))


def recognition_params(setting: Setting):
    """The :class:`~footsee.recognition.RecognitionParams` of a setting (frame counts for its pad rate)."""
    from ..recognition import RecognitionParams

    p = RecognitionParams().with_(look_back=int(setting.look_back), look_ahead=int(setting.look_ahead),
                                  activity_threshold=setting.threshold, matcher=setting.matcher,
                                  tempo_variants=tuple(setting.tempo_variants))
    return p


def _normalization(setting: Setting):
    from ..normalization import NormalizationParams

    factor = setting.pad_rate / 12.0
    return NormalizationParams(calibration_frames=max(int(round(NormalizationParams().calibration_frames * factor)), 1))


@lru_cache(maxsize=4)
def _model(database: str, setting: Setting):
    from ..pipeline import model_from_database

    db = _on_pad(database, setting.pitch_mm, setting.pad_rate)
    return model_from_database(db, recognition_params(setting), normalization=_normalization(setting))


def run_cell(database: str, fold_path: str, setting: Setting) -> dict:
    """Build the model of ``database`` with ``setting``, recognize the session at ``fold_path``, score it.

    Returns one tidy row: the setting's fields, ``fold``, the §7 figures of
    :func:`footsee.reporting.recognition.summary` (rate, n, correct, false
    alarms, error kinds, latency) and ``seconds`` (wall time of the cell).
    """
    from pathlib import Path

    from ..reporting.recognition import run_recognition, summary

    t0 = time.perf_counter()
    session = _on_pad(fold_path, setting.pitch_mm, setting.pad_rate)
    model = _model(database, setting)
    rr = run_recognition(model.database, [session], model=model)
    row = setting.as_dict()
    row["tempo_variants"] = ",".join(f"{r:g}" for r in setting.tempo_variants)
    row["fold"] = Path(fold_path).stem
    row.update(summary(rr.evaluation, model.params, setting.pad_rate))
    row["seconds"] = time.perf_counter() - t0
    return row


def run_cells(database: str, fold_paths, setting: Setting) -> list[dict]:
    """:func:`run_cell` for several folds of one setting (one Dask task: the model is built once)."""
    return [run_cell(database, f, setting) for f in fold_paths]
