"""Writing figures and tables: small files in ``figures/``, each reported with its size.

Figures are PNG at a modest resolution; a PNG that comes out larger than
:data:`MAX_BYTES` is written again at a lower resolution (the repository keeps
generated files small).
"""

from __future__ import annotations

import json
from pathlib import Path

from footsee.paths import PROJECT_ROOT

__all__ = ["FIGURES_DIR", "MAX_BYTES", "figures_dir", "save_figure", "save_table", "save_json", "describe"]

FIGURES_DIR = PROJECT_ROOT / "figures"
#: Largest generated file we accept (bytes).
MAX_BYTES = 300_000


def figures_dir(out: str | Path | None = None) -> Path:
    """The output folder (default ``figures/`` in the project root), created if needed."""
    d = Path(out) if out is not None else FIGURES_DIR
    d.mkdir(parents=True, exist_ok=True)
    return d


def save_figure(fig, path: str | Path, dpi: int = 100, max_bytes: int = MAX_BYTES) -> Path:
    """Save a matplotlib figure as PNG and close it; lower the dpi until the file is small enough."""
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    d = int(dpi)
    try:
        while True:
            fig.savefig(path, dpi=d, format="png")
            if path.stat().st_size <= max_bytes or d <= 40:
                break
            d = int(d * 0.8)
    finally:
        plt.close(fig)
    return path


def save_table(df, path: str | Path, float_format: str = "%.4g") -> Path:
    """Write a pandas table as CSV (index included when it is named)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    keep_index = df.index.name is not None or any(n is not None for n in (df.index.names or []))
    df.to_csv(path, index=keep_index, float_format=float_format)
    return path


def save_json(obj, path: str | Path) -> Path:
    """Write JSON (sorted keys, indented)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj, indent=1, sort_keys=True, default=_jsonable) + "\n")
    return path


def _jsonable(x):
    import numpy as np

    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, Path):
        return str(x)
    raise TypeError(f"not JSON serializable: {type(x).__name__}")


def describe(path: str | Path) -> str:
    """``figures/name.png (123 KB)`` relative to the project root when possible."""
    p = Path(path)
    try:
        shown = p.resolve().relative_to(PROJECT_ROOT)
    except ValueError:
        shown = p
    size = p.stat().st_size if p.exists() else 0
    return f"{shown} ({size / 1000:.0f} KB)"


def recognition_data(quick: bool = False):
    """``(database, sessions, description)`` the recognition figures and sweeps run on.

    ``quick``: the small example (one database, one session); else the
    default data of §7 (:func:`footsee.synth.sessions.load_default`: the database and the four test
    sessions of the other performer, the default benchmark).
    """
    if quick:
        from footsee.synth.sessions import small_example

        db, s = small_example(1)
        return db, [s], "small example"
    from footsee.synth.sessions import load_default

    db, sessions = load_default()
    return db, sessions, "default data"
