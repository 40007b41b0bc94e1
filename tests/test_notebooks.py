"""The course notebooks (examples/, at least one per chapter of the notes, ``ch<N>_<topic>.ipynb``) run
from top to bottom in a fresh kernel, without errors; they are committed without outputs, and running
one writes no file: not into its working folder, not into examples/ (figures are shown inline, or go
through a temporary folder that is removed)."""

from __future__ import annotations

from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))


def _listing(folder: Path) -> dict[str, tuple[int, int]]:
    """Every file below ``folder`` (relative path: (size, mtime in ns)); caches the kernel may leave
    (__pycache__, .ipynb_checkpoints) count too: a notebook should leave none."""
    return {
        str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns) for p in folder.rglob("*") if p.is_file()
    }


def _run(nbclient, nb, tmp_path: Path) -> list[str]:
    """Execute ``nb`` in a fresh kernel whose working folder is an empty folder below ``tmp_path``;
    the files it left there."""
    work = tmp_path / "work"
    work.mkdir()
    client = nbclient.NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(work)}}
    )
    client.execute()
    return sorted(_listing(work))


def test_a_notebook_that_saves_a_figure_is_caught(tmp_path):
    """The check of test_notebook_runs can fail: a cell that saves a figure into the current folder, as
    the notebooks once did (``plot.tracking(runs, "tracking.png")``), leaves a file behind."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("open('tracking.png', 'wb').write(b'x')")])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    assert _run(nbclient, nb, tmp_path) == ["tracking.png"]


def test_there_is_a_notebook_for_every_chapter():
    chapters = sorted({int(p.name[2]) for p in NOTEBOOKS})
    assert chapters == [2, 3, 4, 5, 6, 7, 8]
    assert "ch8_force_control.ipynb" in {p.name for p in NOTEBOOKS}  # chapter 8's second: force control


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in nb.cells if c.cell_type == "code"), (
        f"{path.name} is committed with outputs"
    )
    examples_before = _listing(EXAMPLES)
    written = _run(nbclient, nb, tmp_path)  # raises CellExecutionError naming the cell on any error
    assert written == [], f"{path.name} wrote into its working folder: {written}"
    examples_after = _listing(EXAMPLES)
    changed = sorted(
        k for k in examples_after.keys() | examples_before.keys() if examples_after.get(k) != examples_before.get(k)
    )
    assert changed == [], f"{path.name} changed examples/: {changed}"
    images = sum("image/png" in o.get("data", {}) for c in nb.cells for o in c.get("outputs", []))
    text = "".join(o.get("text", "") for c in nb.cells for o in c.get("outputs", []))
    assert text or images
