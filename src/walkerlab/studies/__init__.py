"""Studies behind the book's chapters: the heavy computations, each returning plain data
(stored with :func:`walkerlab.results.cached`).

Each chapter's module (``paper1``, ``paper2``) has a ``STUDIES`` table, a ``run(name)`` that
loads or computes one study, and a command line built from the two helpers below."""

from __future__ import annotations

import argparse
from typing import Callable, Iterable, Mapping


def compute_studies(run: Callable[[str], dict], names: Iterable[str]) -> None:
    """Load or compute each study with ``run`` and say which it was."""
    for name in names:
        res = run(name)
        when = "from the cache" if res["_from_cache"] else f"computed in {res['_seconds']:.0f} s"
        print(f"{name}: {when}", flush=True)


def studies_main(run: Callable[[str], dict], studies: Mapping, description: str,
                 argv=None) -> int:
    """Command line: compute the named studies (default all, in table order)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("names", nargs="*", help=f"studies (default all): {', '.join(studies)}")
    compute_studies(run, parser.parse_args(argv).names or list(studies))
    return 0
