"""The notebooks as committed: small (outputs at modest resolution), on the python3 kernel, library code only.

``make test`` also runs every notebook top to bottom (nbmake); this checks what a reader browsing the repository
gets: the outputs are there, and no notebook grows past :data:`MAX_BYTES`.
"""

from __future__ import annotations

import json

import pytest

from footsee.paths import PROJECT_ROOT

NOTEBOOKS = sorted((PROJECT_ROOT / "notebooks").glob("*.ipynb"))
#: Largest committed notebook (bytes): figures as 60 dpi JPEG keep the largest, 10_figures, near 0.5 MB.
MAX_BYTES = 600_000


def _code(nb) -> str:
    return "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_small_and_uses_the_library(path):
    size = path.stat().st_size
    assert size <= MAX_BYTES, f"{path.name} is {size / 1000:.0f} KB, over {MAX_BYTES / 1000:.0f} KB"
    nb = json.loads(path.read_text())
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    code = _code(nb)
    assert "sys.path" not in code and "from experiments" not in code and "import experiments" not in code
    assert "widgets" not in nb["metadata"], "widget state stored in the notebook (execute with store_widget_state=False)"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_committed_with_its_outputs(path):
    nb = json.loads(path.read_text())
    code_cells = [c for c in nb["cells"] if c["cell_type"] == "code"]
    ran = [c for c in code_cells if c.get("execution_count")]
    assert len(ran) == len(code_cells), f"{path.name}: {len(code_cells) - len(ran)} code cells not run"
    errors = [o for c in code_cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, f"{path.name}: committed with an error output"


def test_there_is_a_player_and_a_figures_notebook():
    names = {p.name for p in NOTEBOOKS}
    assert {"09_player.ipynb", "10_figures.ipynb"} <= names
