"""Where walkerlab writes generated files.

All generated output goes to a build folder that git ignores. The scripts in ``scripts/``
set the environment variables below explicitly; the defaults serve a user who runs a
notebook by hand from a source checkout.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["build_dir", "checkout_dir", "results_dir"]


def checkout_dir() -> Path:
    """The source checkout walkerlab runs from (holding ``benchmarks/``, ``data/``).

    Raises
    ------
    FileNotFoundError
        When walkerlab is installed without its repository (not an editable install).
    """
    checkout = Path(__file__).resolve().parents[2]
    if (checkout / "pyproject.toml").is_file() and (checkout / "src" / "walkerlab").is_dir():
        return checkout
    raise FileNotFoundError("walkerlab is not running from a source checkout; clone the "
                            "repository and install it with pip install -e")


def build_dir() -> Path:
    """Return the build folder: ``<checkout>/build`` in a source checkout, else ``./build``.

    Returns
    -------
    pathlib.Path
        The folder (not created here).
    """
    try:
        return checkout_dir() / "build"
    except FileNotFoundError:
        return Path.cwd() / "build"


def results_dir() -> Path:
    """Return the folder of claim records: ``$WALKERLAB_RESULTS``, else ``build_dir()/results``.

    Returns
    -------
    pathlib.Path
        The folder (not created here).
    """
    env = os.environ.get("WALKERLAB_RESULTS")
    return Path(env) if env else build_dir() / "results"
