"""Hash-keyed results: the book's heavy computations stored once under a hash of their inputs.

A chapter that needs more than its time budget computes a coarse version live and loads the
full one with :func:`cached`, which stores a JSON file (no pickle) in ``data/cache/`` of the
checkout, named after the computation and a hash of its inputs: a change of any input is a
different file, so a stale result is never used. Set ``WALKERLAB_RECOMPUTE=1`` (or a
comma-separated list of names) to recompute and overwrite, or ``WALKERLAB_STORED_ONLY=1`` to
raise instead of computing a result that is not stored (so that a book build or a notebook run
never starts an hour-long study by accident); the README lists each cached result with its
command.

Each stored file carries ``_digest``, the SHA-256 of its content (everything else in it, the
recorded inputs included) in canonical JSON. A file is used only when that digest matches
and its recorded ``_inputs`` are the inputs asked for; an edited, truncated or misplaced
file raises :class:`StoredResultError` naming it and the command that computes it again.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Callable

from walkerlab.errors import WalkerlabError
from walkerlab.io import canonical_sha256, digest, to_jsonable, write_json_atomic

from .paths import checkout_dir

__all__ = ["cached", "cache_path", "content_digest", "StoredResultError", "CACHE_DIR"]

#: the stored results of the book's studies (the checkout's ``data/cache``)
CACHE_DIR = checkout_dir() / "data" / "cache"


class StoredResultError(WalkerlabError):
    """A stored result that cannot be trusted: unreadable, not matching its digest, or
    recorded for other inputs than its file name says."""


def content_digest(data: dict) -> str:
    """SHA-256 (hex) of ``data`` without its ``_digest`` and ``_from_cache`` entries, in
    canonical JSON (sorted keys, no spaces): the same before writing and after reading,
    since JSON keeps every float exactly."""
    return canonical_sha256({k: v for k, v in data.items() if k not in ("_digest", "_from_cache")})


def _verified(path: Path, name: str, inputs: dict) -> dict:
    """The stored result at ``path``, checked against its digest and the asked inputs."""
    again = (f"delete it and compute it again with python -m walkerbook.studies --compute "
             f"{name} (or set WALKERLAB_RECOMPUTE={name})")
    try:
        data = json.loads(path.read_text("utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise StoredResultError(f"stored result {path} is unreadable ({exc}); {again}") from exc
    if not isinstance(data, dict) or "_digest" not in data:
        raise StoredResultError(f"stored result {path} has no content digest (_digest): it "
                                f"was not written by this code, or was edited; {again}")
    if content_digest(data) != data["_digest"]:
        raise StoredResultError(f"stored result {path} does not match its digest: it was "
                                f"edited or damaged; {again}")
    asked = json.dumps(to_jsonable(inputs), sort_keys=True)
    if json.dumps(data.get("_inputs"), sort_keys=True) != asked:
        raise StoredResultError(f"stored result {path} records other inputs than its name "
                                f"says (copied or renamed from another study?); {again}")
    return data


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
        ``_cpu_seconds`` (its CPU time: the fair figure when the machine was shared),
        ``_digest`` (see the module docstring) and ``_from_cache`` added.

    Raises
    ------
    StoredResultError
        A stored file that is unreadable, does not match its digest, or records other inputs.
    WalkerlabError
        With ``WALKERLAB_STORED_ONLY=1``, when the result is not stored.
    """
    path = cache_path(name, inputs, folder)
    if not path.is_file() and os.environ.get("WALKERLAB_STORED_ONLY") == "1":
        raise WalkerlabError(f"{name} is not stored for the current code ({path.name}); compute "
                             "it with python -m walkerbook.studies.<chapter> " + name
                             + ", or unset WALKERLAB_STORED_ONLY to compute it here")
    if path.is_file() and not _recompute(name):
        data = _verified(path, name, inputs)
        data["_from_cache"] = True
        return data
    start, cpu = time.perf_counter(), time.process_time()
    data = to_jsonable(compute())
    data["_inputs"] = to_jsonable(inputs)
    data["_seconds"] = time.perf_counter() - start
    data["_cpu_seconds"] = time.process_time() - cpu
    data["_digest"] = content_digest(data)
    write_json_atomic(path, data)
    data["_from_cache"] = False
    return data
