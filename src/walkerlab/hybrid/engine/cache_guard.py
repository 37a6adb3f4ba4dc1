"""Keep numba's on-disk cache of the engine consistent with the engine's sources.

numba keys a function's cached machine code on its own source file (its modification time
and size) and on its own bytecode only: it does not notice a change to a jitted function it
calls from another file, whose code it compiled in (numba issue #1833). After such a change
the cached :func:`~walkerlab.hybrid.engine.loop.integrate_core` would run the old helper.
:func:`drop_stale_cache` therefore keeps a digest of all the sources the engine's compiled
code is made of beside numba's cache index of the engine, and when it differs deletes the
engine's cached entries (index and data files) before anything is compiled, so that they
are compiled afresh and cached again. With the sources unchanged it only reads them and the
stamp (well under a millisecond) and the cache is used as before.

This module uses only the standard library and numba, so that it can guard any folder of
jitted modules (the tests use it on a small package of their own).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba.core.caching import FunctionCache

__all__ = ["STAMP_NAME", "cache_dir", "drop_stale_cache", "engine_sources", "sources_digest"]

#: the stamp file beside numba's cache index: the digest of the sources the entries are from
STAMP_NAME = "engine-sources.sha256"

_HERE = Path(__file__).resolve().parent


def engine_sources() -> list[Path]:
    """The sources of the engine's compiled code: the engine's modules and the hybrid
    modules they compile in (the reference-count-free views of ``_nrt.py``, the kernel types
    of ``kernels.py``)."""
    return sorted(_HERE.glob("*.py")) + [_HERE.parent / "_nrt.py", _HERE.parent / "kernels.py"]


def sources_digest(sources) -> str:
    """SHA-256 of the files' names and contents (line endings normalised), in the given
    order."""
    digest = hashlib.sha256()
    for path in sources:
        path = Path(path)
        digest.update(path.name.encode() + b"\0")
        digest.update(path.read_bytes().replace(b"\r\n", b"\n") + b"\0")
    return digest.hexdigest()


def _anchor():
    """A function of this folder, for numba's cache locator."""


def cache_dir() -> Path | None:
    """The folder where numba caches the functions of this module's folder (the same for
    every module in it): under ``NUMBA_CACHE_DIR`` if set, else ``__pycache__`` or numba's
    user-wide cache; ``None`` if numba finds no writable place."""
    try:
        return Path(FunctionCache(_anchor)._cache_path)
    except RuntimeError:
        return None


def drop_stale_cache(sources=None) -> list[Path]:
    """Delete numba's cached entries of the modules of this folder unless they were
    compiled from exactly these sources; call it before any of them compiles.

    Parameters
    ----------
    sources : sequence of path, optional
        All the files the folder's compiled code depends on (default:
        :func:`engine_sources`); the entries of those in this module's folder are deleted.

    Returns
    -------
    list of Path
        The deleted index (``.nbi``) and data (``.nbc``) files (empty when the stamp matched,
        or numba caches nothing).
    """
    sources = engine_sources() if sources is None else [Path(p) for p in sources]
    folder = cache_dir()
    if folder is None:
        return []
    stamp = folder / STAMP_NAME
    digest = sources_digest(sources)
    if stamp.is_file() and stamp.read_text().strip() == digest:
        return []
    prefixes = tuple(f"{p.stem}." for p in sources if p.resolve().parent == _HERE)
    dropped = []
    for entry in folder.iterdir():
        if entry.name.startswith(prefixes) and entry.suffix in (".nbi", ".nbc"):
            try:
                entry.unlink()
            except FileNotFoundError:       # another process dropped it first
                continue
            dropped.append(entry)
    partial = folder / f"{STAMP_NAME}.{os.getpid()}"
    partial.write_text(digest + "\n")
    os.replace(partial, stamp)              # atomic: readers see the old stamp or the new
    return dropped
