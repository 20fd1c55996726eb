"""Running a sweep: every (setting, fold) cell, cached on disk by its key, serially or on ``dask.distributed``.

:func:`run_sweep` looks every cell up in the cache folder first (one JSON
file per cell, named by :func:`~footsee.sweep.grid.cell_key`, written
atomically as its result arrives), so an interrupted sweep resumes where it
stopped; the missing cells run serially (``scheduler="serial"``) or as Dask
tasks: on a ``LocalCluster`` of ``workers`` single-threaded processes by
default, or on the cluster at ``scheduler="tcp://host:port"``. A task is one
setting's missing folds (:func:`~footsee.sweep.cell.run_cells`: the model is
built once for them) on the protocol's file paths (a few hundred bytes); it
reads the database and the folds' sessions from those paths (so the workers
must see the same files: ~6 MB for the default database, ~3 MB a session) and
returns one row per fold (about 1 KB), which the client caches and gathers
into the table. The
result is the same table either way, one row per setting and fold, in grid
order.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import pandas as pd

from ..errors import ValidationError
from .cell import run_cell, run_cells
from .grid import Protocol, Setting, cell_key

__all__ = ["run_sweep", "cells_of"]


def cells_of(protocol: Protocol, settings: Sequence[Setting]) -> list[tuple[Setting, str]]:
    """Every (setting, fold path) of the sweep, settings outermost."""
    return [(s, f) for s in settings for f in protocol.folds]


def _read(path: Path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None  # a damaged cache file is computed again


def _bar(total: int, enabled: bool):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="sweep cells", unit="cell", disable=not enabled)


def _client(scheduler: str, workers: int):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ValidationError("footsee sweep needs dask.distributed: pip install 'dask[distributed]'") from None
    if scheduler == "local":
        cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address="127.0.0.1:0")
        return Client(cluster), cluster
    return Client(scheduler), None


def _by_setting(todo) -> list[tuple[Setting, list[str], list[str]]]:
    """The missing cells grouped per setting: ``(setting, keys, fold paths)``, in grid order."""
    groups: dict[Setting, tuple[list, list]] = {}
    for key, s, f in todo:
        keys, folds = groups.setdefault(s, ([], []))
        keys.append(key)
        folds.append(f)
    return [(s, k, f) for s, (k, f) in groups.items()]


def _run_dask(protocol: Protocol, todo, scheduler: str, workers: int, store) -> None:
    from dask.distributed import as_completed

    client, cluster = _client(scheduler, workers)
    try:
        futures = {client.submit(run_cells, protocol.database, folds, s, pure=False): keys
                   for s, keys, folds in _by_setting(todo)}
        for fut in as_completed(futures):
            for key, row in zip(futures[fut], fut.result()):
                store(key, row)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_sweep(protocol: Protocol, settings: Sequence[Setting], cache: str | Path | None = None,
              scheduler: str = "local", workers: int = 2, progress: bool = False) -> pd.DataFrame:
    """The sweep's table: one row per (setting, fold), cached cells reused (module docstring).

    ``scheduler``: ``"serial"`` (this process), ``"local"`` (a LocalCluster of
    ``workers`` processes on 127.0.0.1) or a scheduler's address.
    """
    cells = cells_of(protocol, settings)
    fingerprint = protocol.fingerprint()
    keys = [cell_key(s, Path(f).stem, fingerprint) for s, f in cells]
    folder = None if cache is None else Path(cache)
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
    rows: dict[str, dict] = {}
    if folder is not None:
        for k in keys:
            got = _read(folder / f"{k}.json")
            if got is not None:
                rows[k] = got
    todo = [(k, s, f) for k, (s, f) in zip(keys, cells) if k not in rows]
    bar = _bar(len(cells), progress)
    bar.update(len(cells) - len(todo))

    def store(key: str, row: dict) -> None:
        rows[key] = row
        if folder is not None:
            from ..io.atomic import write_text

            write_text(folder / f"{key}.json", json.dumps(row))
        bar.update(1)

    try:
        if todo and scheduler == "serial":
            for k, s, f in todo:
                store(k, run_cell(protocol.database, f, s))
        elif todo:
            _run_dask(protocol, todo, scheduler, workers, store)
    finally:
        bar.close()
    table = pd.DataFrame([rows[k] for k in keys])
    table.insert(0, "protocol", protocol.name)
    return table
