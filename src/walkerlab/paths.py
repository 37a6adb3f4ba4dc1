"""Where walkerlab writes generated files.

The library writes only generated code (the walkers' equations and kernels, see
:func:`walkerlab.mechanics.codegen.generated_dir`), into one folder: ``$WALKERLAB_BUILD_DIR``
if set, else ``$XDG_CACHE_HOME/walkerlab`` (default ``~/.cache/walkerlab``). It never reads
or writes a source checkout; the repository's scripts set ``WALKERLAB_BUILD_DIR`` to the
checkout's ``build/``. Numba's own cache is set with ``NUMBA_CACHE_DIR``.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["build_dir"]


def build_dir() -> Path:
    """The folder walkerlab writes generated files to (not created here).

    Returns
    -------
    pathlib.Path
        ``$WALKERLAB_BUILD_DIR``, else ``$XDG_CACHE_HOME/walkerlab``, else
        ``~/.cache/walkerlab``.
    """
    env = os.environ.get("WALKERLAB_BUILD_DIR")
    if env:
        return Path(env)
    cache = os.environ.get("XDG_CACHE_HOME")
    return (Path(cache) if cache else Path.home() / ".cache") / "walkerlab"
