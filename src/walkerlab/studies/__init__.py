"""Studies behind the book's chapters: the heavy computations, each returning plain data
(stored with :func:`walkerlab.results.cached`).

Each chapter's module (``paper1``, ``paper2``, ``paper3``, ``paper5``, ``paper7``) has a
``STUDIES`` table (name -> function and default inputs), a ``run(name)`` that loads or
computes one study, and a command line (``python -m walkerlab.studies.paperN [name ...]``)
built from the helpers below."""

from __future__ import annotations

import argparse
import hashlib
import inspect
from pathlib import Path
from typing import Callable, Iterable

from ..results import cache_path, cached, to_jsonable

__all__ = ["code_digest", "run_study", "study_key", "study_path", "compute_studies",
           "study_main"]


def code_digest(*parts) -> str:
    """16 hex digits of SHA-256 over ``parts`` in order: a module, class or function gives
    its source code, a :class:`~pathlib.Path` its bytes, a string its text. A study's
    digest lists what its result depends on besides its arguments, so that a change to any
    of them recomputes it."""
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, Path):
            h.update(part.read_bytes())
        elif isinstance(part, str):
            h.update(part.encode())
        else:
            h.update(inspect.getsource(part).encode())
    return h.hexdigest()[:16]


def run_study(studies: dict, digest: Callable, name: str) -> dict:
    """The result of study ``name`` from the cache (computed and stored if absent).

    Parameters
    ----------
    studies : dict
        Study name -> ``(function, default inputs)``.
    digest : callable
        ``digest(function) -> str``: a hash of the code and data the study depends on
        besides its arguments; it is part of the cache key, so a change recomputes.
    name : str
    """
    fn, inputs = studies[name]
    return cached(name, study_key(studies, digest, name), lambda: to_jsonable(fn(**inputs)))


def study_path(studies: dict, digest: Callable, name: str) -> Path:
    """Where study ``name`` is stored for the current code (the file may not exist yet)."""
    return cache_path(name, study_key(studies, digest, name))


def study_key(studies: dict, digest: Callable, name: str) -> dict:
    """The cache key of study ``name``: its default inputs and the digest of its code."""
    fn, inputs = studies[name]
    return dict(inputs, _depends=digest(fn))


def compute_studies(run: Callable[[str], dict], names: Iterable[str]) -> None:
    """Load or compute each study with ``run`` and say which it was."""
    for name in names:
        res = run(name)
        when = "from the cache" if res["_from_cache"] else f"computed in {res['_seconds']:.0f} s"
        print(f"{name}: {when}", flush=True)


def study_main(studies: dict, run: Callable[[str], dict], description: str,
               argv=None) -> int:
    """Command line of a study module: compute (or load) the named studies, default all in
    table order."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("names", nargs="*", help=f"studies (default all): {', '.join(studies)}")
    compute_studies(run, parser.parse_args(argv).names or list(studies))
    return 0
