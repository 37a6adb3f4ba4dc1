"""Assemble the book's source tree in a build folder.

Copies ``book/`` (without ``_build``) and the notebooks into ``--dest`` (default
``build/book-src``), folds every code cell of the copied notebooks behind a toggle (the
``hide-input`` tag: the rendered pages lead with the text and the figures, and a click shows
the code), and sets ``execute.execute_notebooks`` in the copied ``_config.yml``:
``force`` makes Jupyter Book execute every notebook (scripts/book), ``off`` renders the
notebooks as they are (scripts/test, after nbmake has executed the staged copies in place).

Usage: python scripts/stage_book.py [--book DIR] [--notebooks DIR] [--dest DIR] --execute MODE
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]


def stage(book: Path, notebooks: Path, dest: Path, execute: str) -> Path:
    """Copy the book and notebooks into ``dest`` and set the execution mode; return ``dest``."""
    if not (book / "_config.yml").is_file():
        raise SystemExit(f"{book} has no _config.yml")
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(book, dest, ignore=shutil.ignore_patterns("_build", ".ipynb_checkpoints"))
    nb_dest = dest / "notebooks"
    nb_dest.mkdir(exist_ok=True)
    for nb in sorted(notebooks.glob("*.ipynb")):
        shutil.copy2(nb, nb_dest / nb.name)
    for nb in sorted(dest.rglob("*.ipynb")):
        fold_code(nb)
    config_path = dest / "_config.yml"
    config = yaml.safe_load(config_path.read_text("utf-8"))
    config.setdefault("execute", {})["execute_notebooks"] = execute
    config_path.write_text(yaml.safe_dump(config, sort_keys=False), "utf-8")
    return dest


#: cell tags that already say how a cell's input is shown
SHOWN_AS = ("hide-input", "remove-input", "hide-cell", "remove-cell", "show-input")


def fold_code(path: Path) -> None:
    """Tag every code cell of notebook ``path`` ``hide-input`` (in place), unless a tag of
    :data:`SHOWN_AS` already says how it is shown."""
    nb = json.loads(path.read_text("utf-8"))
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        tags = cell.setdefault("metadata", {}).setdefault("tags", [])
        if not any(t in SHOWN_AS for t in tags):
            tags.append("hide-input")
    path.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", "utf-8")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--book", type=Path, default=REPO / "book")
    parser.add_argument("--notebooks", type=Path, default=REPO / "notebooks")
    parser.add_argument("--dest", type=Path, default=REPO / "build" / "book-src")
    parser.add_argument("--execute", choices=("force", "off"), required=True)
    args = parser.parse_args(argv)
    print(stage(args.book, args.notebooks, args.dest, args.execute))
    return 0


if __name__ == "__main__":
    sys.exit(main())
