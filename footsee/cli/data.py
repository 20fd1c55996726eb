"""``footsee data``: what shared real data was found, and where."""

from __future__ import annotations

import argparse

NAME = "data"
HELP = "summarize the shared real data found"
DESCRIPTION = ("Count the real mocap and pressure files in the shared data folder\n"
               "(FOOTSEE_SHARED_DATA, by default ../shared/data beside the project).")

#: (label, folder below the shared data, file pattern)
_ROWS = (
    ("HDM05 ASF skeletons", "mocap/hdm05", "*.asf"),
    ("HDM05 AMC takes", "mocap/hdm05", "*.amc"),
    ("Bandai-Namco BVH takes", "mocap/bandai", "*.bvh"),
    ("Tekscan F-Scan recordings", "pressure/footpress_fscan", "*.asf"),
    ("MUN104 templates", "pressure/mun104_template", "*.csv"),
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``data`` takes no options."""


def run(args: argparse.Namespace) -> int:
    from ..paths import shared_data_dir

    root = shared_data_dir()
    print(f"shared real data: {root}")
    if not root.is_dir():
        print("  not found (set FOOTSEE_SHARED_DATA to the folder holding mocap/ and pressure/)")
        return 0
    for label, sub, pattern in _ROWS:
        folder = root / sub
        n = len(list(folder.glob(pattern))) if folder.is_dir() else 0
        print(f"  {label:28s} {n:4d}  ({sub})")
    hdm = root / "mocap" / "hdm05"
    if hdm.is_dir():
        actors = sorted({p.name.split("_")[1] for p in hdm.glob("HDM_*_*.amc")})
        print(f"  HDM05 performers: {', '.join(actors)}")
    return 0
