"""Where walkerlab writes generated files.

All generated output goes to a build folder that git ignores. The scripts in ``scripts/``
set the environment variables below explicitly; the defaults serve a user who runs a
notebook by hand from a source checkout.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["build_dir", "results_dir"]


def build_dir() -> Path:
    """Return the build folder: ``<checkout>/build`` in a source checkout, else ``./build``.

    Returns
    -------
    pathlib.Path
        The folder (not created here).
    """
    checkout = Path(__file__).resolve().parents[2]
    if (checkout / "pyproject.toml").is_file() and (checkout / "src" / "walkerlab").is_dir():
        return checkout / "build"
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
