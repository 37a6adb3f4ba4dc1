"""Studies behind the book's chapters: the heavy computations, each returning plain data
(stored with :func:`walkerlab.results.cached`).

Each chapter's module (:data:`MODULES`) has a ``STUDIES`` table (name -> function and default
inputs), an ``_inputs_digest(function)`` (the hash of the code and data a study depends on
besides its arguments), a ``run(name)`` that loads or computes one study, and a command line
(``python -m walkerlab.studies.paperN [name ...]``) built from the helpers below. Results that
no current study can read (left by older code) are listed by :func:`stale_results` and
deleted by ``python -m walkerlab.studies --prune``."""

from __future__ import annotations

import argparse
import hashlib
import importlib
import inspect
from pathlib import Path
from typing import Callable, Iterable

from ..results import CACHE_DIR, cache_path, cached, to_jsonable

__all__ = ["MODULES", "code_digest", "run_study", "study_key", "study_path", "stored_paths",
           "stale_results", "compute_studies", "study_main"]

#: the chapters' study modules (``walkerlab.studies.<name>``)
MODULES = ("paper1", "paper2", "paper3", "paper5", "paper6", "paper7")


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


def stored_paths(module: str) -> dict:
    """Study name -> where its result is stored for the current code, for the chapter
    module ``module`` (one of :data:`MODULES`; the files may not exist yet)."""
    mod = importlib.import_module(f"{__name__}.{module}")
    return {name: study_path(mod.STUDIES, mod._inputs_digest, name) for name in mod.STUDIES}


def stale_results(folder: str | Path | None = None) -> list:
    """Stored study results in ``folder`` (default ``data/cache``) that no current study
    reads: they belong to older code or to removed studies.

    Returns
    -------
    list of Path
        Sorted; files of every chapter module's prefix (``paper1-*.json``, ...) only.
    """
    folder = Path(folder) if folder is not None else CACHE_DIR
    current = {path.name for module in MODULES for path in stored_paths(module).values()}
    return sorted(path for module in MODULES for path in folder.glob(f"{module}-*.json")
                  if path.name not in current)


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
