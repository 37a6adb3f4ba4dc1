"""The layering the architecture page states: the library never imports the book's machinery
and never reads the source checkout."""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LIBRARY = sorted((REPO / "src" / "walkerlab").rglob("*.py"))


def _imported_modules(path: Path) -> set:
    tree = ast.parse(path.read_text("utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
    return found


@pytest.mark.parametrize("path", LIBRARY, ids=lambda p: str(p.relative_to(REPO / "src")))
def test_the_library_never_imports_the_book_machinery(path):
    assert not {m for m in _imported_modules(path) if m.split(".")[0] == "walkerbook"}


@pytest.mark.parametrize("path", LIBRARY, ids=lambda p: str(p.relative_to(REPO / "src")))
def test_the_library_finds_its_files_in_its_own_package(path):
    """Package data is read through importlib.resources or beside the module, never by
    climbing out of the package to the checkout (``Path(__file__).parents[2] / "data"``)."""
    tree = ast.parse(path.read_text("utf-8"))
    climbs = [node.lineno for node in ast.walk(tree)
              if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Attribute)
              and node.value.attr == "parents"]
    assert not climbs, f"lines {climbs} climb out of the package"
