"""Hash-keyed results: heavy computations stored once under a hash of their inputs.

A chapter that needs more than its time budget computes a coarse version live and loads the
full one with :func:`cached`, which stores a JSON file (no pickle) in ``data/cache/`` named
after the computation and a hash of its inputs — a change of any input is a different file,
so a stale result is never used. Set ``WALKERLAB_RECOMPUTE=1`` (or a comma-separated list of
names) to recompute and overwrite; the README lists each cached result with its command.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from pathlib import Path
from typing import Callable

import numpy as np

from .errors import WalkerlabError

__all__ = ["cached", "cache_path", "CACHE_DIR", "to_jsonable", "stored_complex", "write_json_atomic",
           "digest"]

CACHE_DIR = Path(__file__).resolve().parents[2] / "data" / "cache"   # the checkout's data/


def to_jsonable(value):
    """Convert numpy scalars/arrays and complex numbers (as [re, im]) for JSON."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (complex, np.complexfloating)):
        return [float(value.real), float(value.imag)]
    if isinstance(value, (np.floating,)):
        return float(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    return value


def stored_complex(pairs) -> np.ndarray:
    """Complex numbers back from their stored form: :func:`to_jsonable` writes a complex
    number as ``[re, im]``, so an array of them is nested lists whose last axis has length 2.

    Parameters
    ----------
    pairs : array_like
        ``[re, im]`` pairs, shape ``(..., n, 2)`` (e.g. a stored list of multipliers); a
        single number is ``[[re, im]]``. A flat list is refused even when it has two
        entries: ``[0.5, 0.9]`` is as likely two real numbers as one complex one. So a
        single complex number stored by :func:`to_jsonable` (``[re, im]``) is read back
        with ``stored_complex([pair])[0]``.

    Returns
    -------
    ndarray of complex, shape ``pairs.shape[:-1]``

    Raises
    ------
    WalkerlabError
        If the array has fewer than two axes or its last axis is not of length 2 (e.g. real
        numbers stored as plain floats).
    """
    a = np.asarray(pairs, dtype=float)
    if a.ndim < 2 or a.shape[-1] != 2:
        raise WalkerlabError(f"expected a list of [re, im] pairs (at least two axes, the last "
                             f"of length 2), got shape {a.shape}; a single complex number is "
                             "[[re, im]], and real values are stored as plain numbers")
    return a[..., 0] + 1j * a[..., 1]


def digest(name: str, inputs: dict) -> str:
    """16 hex digits of SHA-256 over ``name`` and the JSON form of ``inputs`` (sorted keys)."""
    text = json.dumps({"name": name, "inputs": to_jsonable(inputs)}, sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def cache_path(name: str, inputs: dict, folder=None) -> Path:
    """Where the result of ``name`` for ``inputs`` is (or would be) stored."""
    folder = Path(folder) if folder is not None else CACHE_DIR
    return folder / f"{name}-{digest(name, inputs)}.json"


def _recompute(name: str) -> bool:
    flag = os.environ.get("WALKERLAB_RECOMPUTE", "")
    return flag == "1" or name in {s.strip() for s in flag.split(",") if s.strip()}


def cached(name: str, inputs: dict, compute: Callable[[], dict], *, folder=None) -> dict:
    """The result of ``compute()`` for ``inputs``, from the cache or computed and stored.

    Parameters
    ----------
    name : str
        Name of the computation (file-name safe).
    inputs : dict
        Everything the result depends on (JSON-serialisable after :func:`to_jsonable`).
    compute : callable
        Returns a dict of JSON-serialisable values.
    folder : path, optional
        Default ``data/cache``.

    Returns
    -------
    dict
        The result, with ``_inputs``, ``_seconds`` (wall time of the computation),
        ``_cpu_seconds`` (its CPU time: the fair figure when the machine was shared) and
        ``_from_cache`` added.
    """
    path = cache_path(name, inputs, folder)
    if path.is_file() and not _recompute(name):
        try:
            data = json.loads(path.read_text("utf-8"))
        except json.JSONDecodeError as exc:
            raise WalkerlabError(f"cached result {path} is corrupt ({exc}); delete it or set "
                                 f"WALKERLAB_RECOMPUTE={name}") from exc
        data["_from_cache"] = True
        return data
    start, cpu = time.perf_counter(), time.process_time()
    data = to_jsonable(compute())
    data["_inputs"] = to_jsonable(inputs)
    data["_seconds"] = time.perf_counter() - start
    data["_cpu_seconds"] = time.process_time() - cpu
    write_json_atomic(path, data)
    data["_from_cache"] = False
    return data


def write_json_atomic(path, data, indent: int | None = 1) -> None:
    """Write ``data`` as JSON to ``path`` through a temporary file in the same folder and an
    atomic rename: a reader (or a run interrupted mid-write) never sees a partial file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh, indent=indent)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
