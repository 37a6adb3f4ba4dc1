"""Plain-data input and output: JSON-ready conversion of numpy values, complex numbers
stored as ``[re, im]`` pairs and back, and atomic JSON writes (a reader never sees a partial
file). Used by the stored reference gaits and by anything that stores results as JSON."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from .errors import WalkerlabError

__all__ = ["to_jsonable", "stored_complex", "canonical_sha256", "digest", "write_json_atomic"]


def to_jsonable(value):
    """Convert numpy scalars/arrays and complex numbers (as [re, im]) for JSON; a dataclass
    instance (e.g. a :class:`~walkerlab.PseudoArclength`) becomes the dict of its fields."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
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


def canonical_sha256(data) -> str:
    """SHA-256 (64 hex digits) of ``data`` in canonical JSON (sorted keys, no spaces): the
    same before writing and after reading back, since JSON keeps every float exactly. The
    check of stored files (study results, sweep chunks); ``data`` must be JSON-ready."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def digest(name: str, inputs: dict) -> str:
    """16 hex digits of SHA-256 over ``name`` and the JSON form of ``inputs`` (sorted keys)."""
    text = json.dumps({"name": name, "inputs": to_jsonable(inputs)}, sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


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
