"""Studies behind the book's chapters: the heavy computations, each returning plain data
(stored with :func:`walkerlab.results.cached`).

Each chapter's module (:data:`MODULES`) has a ``STUDIES`` table (name -> function and default
inputs), an ``_inputs_digest(function)`` (the hash of the study's own code and the data files
it reads), a ``run(name)`` that loads or computes one study, and a command line
(``python -m walkerlab.studies.paperN [name ...]``) built from the helpers below. Results that
no current study can read (left by older code) are listed by :func:`stale_results` and
deleted by ``python -m walkerlab.studies --prune``.

A study's cache key (:func:`study_key`) holds its default inputs, its own digest and
:func:`library_digest`, the hash of every numerical module of the library and of the versions
of Python and the numerical packages: a change of code anywhere in the models, integrators,
analysis or control code recomputes every study, so a stored result is always the one the
current code gives (bit for bit). Docstrings and comments are not part of any digest
(:func:`normalised_code`), so documentation can be edited without a recompute."""

from __future__ import annotations

import argparse
import ast
import hashlib
import importlib
import inspect
import json
import platform
import textwrap
from importlib.metadata import PackageNotFoundError, version
from functools import lru_cache
from pathlib import Path
from typing import Callable, Iterable

from ..results import CACHE_DIR, cache_path, cached, to_jsonable

__all__ = ["MODULES", "NOT_NUMERICS", "DATA_SUFFIXES", "TEXT_SUFFIXES", "DEPENDENCIES",
           "code_digest", "normalised_code", "constants_of", "upstream_keys", "library_digest",
           "dependency_versions",
           "source_digest", "run_study", "study_key", "study_path",
           "stored_paths", "stale_results", "compute_studies", "study_main"]

#: the chapters' study modules (``walkerlab.studies.<name>``)
MODULES = ("paper1", "paper2", "paper3", "paper5", "paper6", "paper7")

#: modules of the library (paths relative to the package) that no computed number depends
#: on: plotting, the claim records, the conformance checks, progress lines and folder names.
#: Every other source file of the package outside ``studies/`` is in :func:`library_digest`.
NOT_NUMERICS = ("viz.py", "claims.py", "conformance.py", "progress.py", "paths.py",
                "claims_catalogue.json")

#: the kinds of package data file :func:`source_digest` hashes besides ``*.py`` (any other
#: file in the package folder, e.g. an editor's backup, is not part of the library)
DATA_SUFFIXES = (".json", ".csv", ".tsv", ".txt", ".npy", ".npz")

#: data files whose line endings are normalised before hashing
TEXT_SUFFIXES = (".py", ".json", ".csv", ".tsv", ".txt")

#: the packages whose versions are part of :func:`library_digest`: results are bit-identical
#: only for the same interpreter, linear algebra, symbolic derivation and compiler
DEPENDENCIES = ("numpy", "scipy", "sympy", "numba", "llvmlite")


def code_digest(*parts) -> str:
    """16 hex digits of SHA-256 over ``parts`` in order: a module, class or function gives
    its code (:func:`normalised_code`: docstrings, comments and layout do not count), a
    :class:`~pathlib.Path` its bytes (line endings of text normalised), a string its text. A study's
    digest lists what its result depends on besides its arguments, so that a change to any
    of them recomputes it."""
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, Path):
            h.update(_file_bytes(part))
        elif isinstance(part, str):
            h.update(part.encode())
        else:
            h.update(normalised_code(inspect.getsource(part)).encode())
        h.update(b"\0")
    return h.hexdigest()[:16]


def normalised_code(source: str) -> str:
    """Python source reduced to what it computes: the dump of its syntax tree with every
    docstring (the leading string of a module, class or function body) removed. Comments,
    blank lines, line breaks and indentation of the whole text do not appear in it, so
    editing documentation does not change a digest, while any change of code does. Code
    that reads its own ``__doc__`` would escape the digest (no numerical code does).

    Raises
    ------
    SyntaxError
        If ``source`` is not a complete Python text (an indented one, such as a method's
        source, is parsed inside a block).
    """
    try:
        tree = ast.parse(textwrap.dedent(source))
    except IndentationError:          # a flush-left line (a multi-line string) in a method
        tree = ast.parse("if True:\n" + source)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                    and isinstance(body[0].value.value, str)):
                node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree)


def _file_bytes(path: Path) -> bytes:
    """A data file's bytes; for a text file (:data:`TEXT_SUFFIXES`) with Windows line
    endings made Unix ones, so that a checkout that converts them hashes the same."""
    data = path.read_bytes()
    return data.replace(b"\r\n", b"\n") if path.suffix in TEXT_SUFFIXES else data


#: upper-case tables of the study modules that hold functions, not data (never in a digest
#: as values: a study's dependence on other studies is :func:`upstream_keys`)
_TABLES = ("STUDIES", "STUDY_HELPERS", "STUDY_UPSTREAM")


def constants_of(*functions) -> str:
    """The values a function's source only names, as sorted JSON text: its default
    arguments and the plain-data module constants (upper-case globals whose values are
    numbers, strings, or tuples, lists and dicts of them) its code refers to, for digests
    that hash single functions. The study tables (``STUDIES``, ``STUDY_HELPERS``,
    ``STUDY_UPSTREAM``) are left out.

    Parameters
    ----------
    *functions : function
        Plain Python functions (their nested functions and comprehensions are included).

    Raises
    ------
    TypeError
        If a constant the code uses holds something other than plain data (its value could
        not be part of a digest: list what it depends on in the study's digest instead).
    """
    found = {}
    for fn in functions:
        names, stack = set(), [fn.__code__]
        while stack:
            code = stack.pop()
            names.update(code.co_names)
            stack.extend(c for c in code.co_consts if inspect.iscode(c))
        values = {f"{fn.__qualname__}.defaults": fn.__defaults__,
                  f"{fn.__qualname__}.kwdefaults": fn.__kwdefaults__}
        values.update((name, fn.__globals__[name]) for name in names
                      if name.isupper() and name in fn.__globals__ and name not in _TABLES)
        for name, value in values.items():
            try:
                found[name] = json.dumps(to_jsonable(value), sort_keys=True)
            except TypeError as exc:
                raise TypeError(f"constant {name} used by {fn.__qualname__} is not plain data "
                                f"({exc}); name what it depends on in the study's digest "
                                "instead") from exc
    return json.dumps(found, sort_keys=True)


def upstream_keys(module: str, *names: str) -> str:
    """The full cache keys (:func:`study_key`) of studies ``names`` of chapter module
    ``module``, as sorted JSON text, for the digest of a study that loads their results: a
    change of their code, inputs, helpers or upstream studies then changes its key too.

    Parameters
    ----------
    module : str
        One of :data:`MODULES`.
    *names : str
        Study names of that module (keys of its ``STUDIES``).
    """
    mod = importlib.import_module(f"{__name__}.{module}")
    keys = {name: study_key(mod.STUDIES, mod._inputs_digest, name) for name in names}
    return json.dumps(to_jsonable(keys), sort_keys=True)


@lru_cache(maxsize=1)
def library_digest() -> str:
    """16 hex digits of SHA-256 over the library's numerical code (:func:`source_digest` of
    the installed package) and the versions of Python and of :data:`DEPENDENCIES`
    (:func:`dependency_versions`). It covers the walker derivation and kernel templates, the
    integrators, the analysis, control and gait code; docstrings and comments do not count.
    Computed once per process, when ``walkerlab.studies`` is imported, so editing the source
    afterwards (while a notebook or a study runs) does not change the key its results are
    stored under."""
    versions = json.dumps(dependency_versions(), sort_keys=True)
    return code_digest(source_digest(Path(__file__).resolve().parents[1]), versions)


def dependency_versions() -> dict:
    """Versions of the interpreter (implementation and version) and of each package of
    :data:`DEPENDENCIES` (``None`` if it is not installed)."""
    found = {"python": f"{platform.python_implementation()} {platform.python_version()}"}
    for name in DEPENDENCIES:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = None
    return found


def source_digest(root: str | Path) -> str:
    """16 hex digits of SHA-256 over the files of the package folder ``root`` outside
    ``studies/`` and :data:`NOT_NUMERICS`, with their relative paths, in sorted order: a
    ``*.py`` file by its :func:`normalised_code` (so editing a docstring or a comment does
    not change the digest), a package data file (:data:`DATA_SUFFIXES`) by its bytes (line
    endings of text normalised). Hidden files and folders, ``__pycache__``, other kinds of
    file and broken symbolic links are skipped.

    Raises
    ------
    SyntaxError
        If a ``*.py`` file of the package does not parse (the message names it: fix it, or
        move it out of the package folder).
    """
    root = Path(root)
    h = hashlib.sha256()
    for f in sorted(root.rglob("*")):
        rel = f.relative_to(root)
        if (not f.is_file() or rel.parts[0] == "studies" or rel.as_posix() in NOT_NUMERICS
                or any(part.startswith(".") or part == "__pycache__" for part in rel.parts)
                or f.suffix not in (".py",) + DATA_SUFFIXES):
            continue
        if f.suffix == ".py":
            try:
                body = normalised_code(f.read_text("utf-8")).encode()
            except SyntaxError as exc:
                raise SyntaxError(f"{f} does not parse ({exc}); the library digest hashes "
                                  "every module of the package: fix it or move it out") from exc
        else:
            body = _file_bytes(f)
        h.update(rel.as_posix().encode() + b"\0" + body + b"\0")
    return h.hexdigest()[:16]


def run_study(studies: dict, digest: Callable, name: str) -> dict:
    """The result of study ``name`` from the cache (computed and stored if absent).

    Parameters
    ----------
    studies : dict
        Study name -> ``(function, default inputs)``.
    digest : callable
        ``digest(function) -> str``: a hash of the study's own code and the data files it
        reads; it is part of the cache key (with :func:`library_digest`), so a change
        recomputes.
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
    """The cache key of study ``name``: its default inputs, the digest of its own code and
    data (``digest(function)``) and the digest of the library's numerics
    (:func:`library_digest`)."""
    fn, inputs = studies[name]
    return dict(inputs, _depends=digest(fn), _library=library_digest())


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


library_digest()      # fixed at import (see its docstring)
