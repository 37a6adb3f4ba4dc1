"""The paper notebooks as committed: the six of them, without outputs, each opening with its
paper reference and claims, each listed in the book's table of contents."""

from pathlib import Path

import nbformat
import pytest
import yaml

from walkerbook.claims import catalogue

REPO = Path(__file__).resolve().parents[1]
STEMS = ["01-2d-3d-transitions", "02-normal-forms", "03-quasiperiodic-grazing",
         "04-discontinuity-control", "05-gait-control", "06-musculoskeletal-model"]
BOOK_NOTEBOOKS = sorted(p for p in (REPO / "book").rglob("*.ipynb")
                        if "_build" not in p.parts and ".ipynb_checkpoints" not in p.parts)
ALL_NOTEBOOKS = sorted(REPO.glob("notebooks/*.ipynb")) + BOOK_NOTEBOOKS


def test_the_six_paper_notebooks_exist():
    assert sorted(p.stem for p in REPO.glob("notebooks/*.ipynb")) == STEMS


@pytest.mark.parametrize("path", ALL_NOTEBOOKS, ids=lambda p: p.name)
def test_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    dirty = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and (c.outputs or c.execution_count is not None)]
    assert not dirty, f"{path.name}: cells {dirty} hold outputs; clear them before committing"


@pytest.mark.parametrize("stem", STEMS)
def test_opens_with_reference_and_claims(stem):
    nb = nbformat.read(REPO / "notebooks" / f"{stem}.ipynb", as_version=4)
    first = nb.cells[0]
    assert first.cell_type == "markdown" and first.source.startswith("# ")
    assert "**Paper.**" in first.source
    for claim in catalogue(stem):
        assert f"`{claim['id']}`" in first.source, f"{stem} does not list {claim['id']}"
    assert f'ClaimRecorder("{stem}")' in "".join(c.source for c in nb.cells)


def test_every_notebook_is_in_the_table_of_contents():
    toc = yaml.safe_load((REPO / "book" / "_toc.yml").read_text())
    files = {ch["file"] for part in toc["parts"] for ch in part["chapters"]}
    for stem in STEMS:
        assert f"notebooks/{stem}" in files
    for path in BOOK_NOTEBOOKS:
        assert path.relative_to(REPO / "book").with_suffix("").as_posix() in files


@pytest.mark.parametrize("path", ALL_NOTEBOOKS, ids=lambda p: p.name)
def test_no_control_characters_in_cells(path):
    """A backslash escape lost in a generator ("\\v" of "\\varepsilon" as a vertical tab)
    breaks the math on the rendered page."""
    nb = nbformat.read(path, as_version=4)
    bad = [(i, repr(ch)) for i, c in enumerate(nb.cells) for ch in set(c.source)
           if ord(ch) < 32 and ch not in "\n\t"]
    assert not bad, f"{path.name}: control characters in cells {bad}"


@pytest.mark.parametrize("stem", STEMS)
def test_a_chapter_computes_no_verdict_in_a_cell(stem):
    """Claims are judged by the chapter module's verdict functions (walkerbook.chapters);
    a chapter only records them (``record.record``) or says a claim is not attempted."""
    nb = nbformat.read(REPO / "notebooks" / f"{stem}.ipynb", as_version=4)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "record.check(" not in code and "checks={" not in code
    assert "record.record(" in code
