"""Where the book's machinery reads and writes: the source checkout, its ``build/`` folder and
the folder of claim records. The library itself never reads the checkout
(:func:`walkerlab.paths.build_dir` is its only folder)."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["checkout_dir", "build_dir", "results_dir"]


def checkout_dir() -> Path:
    """The source checkout the book runs from (holding ``data/``, ``notebooks/``, ``book/``).

    Raises
    ------
    FileNotFoundError
        When walkerbook does not run from a clone of the repository (``src/walkerbook`` of a
        checkout with ``pyproject.toml`` beside ``src``).
    """
    checkout = Path(__file__).resolve().parents[2]
    if (checkout / "pyproject.toml").is_file() and (checkout / "src" / "walkerbook").is_dir():
        return checkout
    raise FileNotFoundError("walkerbook is not running from a source checkout; clone the "
                            "repository and run its scripts/book or scripts/test")


def build_dir() -> Path:
    """The checkout's ``build/`` folder (git-ignored; not created here)."""
    return checkout_dir() / "build"


def results_dir() -> Path:
    """The folder of claim records: ``$WALKERLAB_RESULTS``, else ``build/results`` of the
    checkout (not created here)."""
    env = os.environ.get("WALKERLAB_RESULTS")
    return Path(env) if env else build_dir() / "results"
