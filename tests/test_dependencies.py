"""The declared dependencies match the imports.

``pyproject.toml`` declares what the package imports (``dependencies``) and, in
extras, what only tests (``test``), experiments (``experiments``) and the
optional real-data readers (``data``) import; ``environment.yml`` mirrors all
of them for conda users. Imports are read from the source (every ``import``,
also inside functions), mapped to their distributions by the installed
metadata.
"""

from __future__ import annotations

import ast
import functools
import re
import sys
import tomllib
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
#: Conda-forge names that differ from the PyPI ones.
CONDA_NAMES = {"tables": "pytables"}
#: Imported distributions that come with the interpreter's tooling rather than being declared.
TOOLING = {"pip", "setuptools"}


def _name(requirement: str) -> str:
    return re.split(r"[<>=!~\[; ]", requirement.strip(), maxsplit=1)[0].lower().replace("_", "-")


def _declared(*groups: str) -> set[str]:
    names = {_name(r) for r in PYPROJECT["dependencies"]} if "core" in groups else set()
    for g in groups:
        names |= {_name(r) for r in PYPROJECT.get("optional-dependencies", {}).get(g, [])}
    return names


@functools.cache
def _imports(folder: str) -> frozenset[str]:
    """Top-level names of every absolute import in ``folder``'s Python files."""
    out = set()
    for path in (ROOT / folder).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                out |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                out.add(node.module.split(".")[0])
    return frozenset(out)


@functools.cache
def _distributions(folder: str) -> frozenset[str]:
    dists = _packages()
    local = {"footsee", "experiments", "tests", "benchmarks"} | {p.stem for p in (ROOT / folder).glob("*.py")} \
        | {p.parent.name for p in (ROOT / "tests").glob("*/__init__.py")}  # tests/reference/: frozen references
    out = set()
    for mod in _imports(folder) - set(sys.stdlib_module_names) - local:
        assert mod in dists, f"{folder}: {mod!r} is imported but no installed distribution provides it"
        out |= {d.lower().replace("_", "-") for d in dists[mod]}
    return frozenset(out - TOOLING)


@functools.cache
def _packages() -> dict[str, list[str]]:
    return packages_distributions()


@pytest.mark.parametrize("folder, groups", [("footsee", ("core", "data", "experiments")),
                                            ("tests", ("core", "test", "data", "experiments")),
                                            ("experiments", ("core", "experiments")),
                                            ("benchmarks", ("core", "experiments"))])
def test_every_import_is_declared(folder, groups):
    missing = _distributions(folder) - _declared(*groups)
    assert not missing, f"{folder} imports {sorted(missing)}, declared in none of {groups}"


def test_every_declared_dependency_is_imported_by_the_package():
    """The core dependencies are what ``footsee`` imports (the extras may hold runners: pytest-xdist, nbmake)."""
    unused = _declared("core") - _distributions("footsee")
    assert not unused, f"declared but not imported by footsee: {sorted(unused)}"


def test_the_extras_hold_only_what_the_package_does_not_import_at_its_core():
    core = _declared("core")
    for extra in ("test", "data", "experiments"):
        assert not _declared(extra) & core, extra


def test_environment_yml_mirrors_pyproject():
    text = (ROOT / "environment.yml").read_text()
    listed = {_name(m.group(1)) for m in re.finditer(r"^\s*-\s+([A-Za-z0-9_.\-]+)", text, flags=re.M)}
    want = {CONDA_NAMES.get(n, n) for n in _declared("core", "test", "data", "experiments")}
    assert not want - listed, f"environment.yml lacks {sorted(want - listed)}"
