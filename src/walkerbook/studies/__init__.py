"""Studies behind the book's chapters: the heavy computations, each returning plain data
(stored with :func:`walkerbook.cache.cached`).

Each chapter's module (:data:`MODULES`, named after its notebook; its results keep the
paper's prefix, :data:`PREFIXES`) has a ``STUDIES`` table (name -> function and default
inputs), an ``_inputs_digest(function)`` (the hash of the study's own code and the data files
it reads), a ``run(name)`` that loads or computes one study, and a command line
(``python -m walkerbook.studies.ch01_transitions [name ...]``) built from the helpers below.
Results that no current study can read (left by older code) are listed by
:func:`stale_results` and deleted by ``python -m walkerbook.studies --prune``.

A study's cache key (:func:`study_key`) holds its default inputs, its own digest and
:func:`library_digest` of its chapter: the hash of the library code the chapter module
imports, directly or through the modules it imports (:func:`import_closure`), and of the
versions of Python and the numerical packages. A change of that code recomputes the chapter's
studies, so a stored result is always the one the current code gives (bit for bit); a change
elsewhere in the library (a walker, for the van der Pol chapter) does not. Docstrings and
comments are not part of any digest (:func:`normalised_code`), so documentation can be edited
without a recompute."""

from __future__ import annotations

import argparse
import ast
import hashlib
import importlib
import importlib.util
import inspect
import json
import platform
import sys
import textwrap
from importlib.metadata import PackageNotFoundError, version
from functools import lru_cache
from pathlib import Path
from typing import Callable, Iterable

from ..cache import CACHE_DIR, cache_path, cached
from walkerlab.io import to_jsonable

__all__ = ["MODULES", "PREFIXES", "LIBRARY", "DATA_FOLDERS", "DATA_SUFFIXES", "TEXT_SUFFIXES",
           "DEPENDENCIES", "code_digest", "normalised_code", "constants_of", "upstream_keys",
           "library_digest", "dependency_versions", "import_closure", "closure_digest",
           "run_study", "study_key", "study_path", "stored_paths", "stale_results",
           "compute_studies", "study_main"]

#: the chapters' study modules (``walkerbook.studies.<name>``), named after their notebooks
MODULES = ("ch01_transitions", "ch02_normal_forms", "ch03_quasiperiodic",
           "ch04_discontinuity_control", "ch05_gait_control", "ch06_musculoskeletal")

#: the prefix of each chapter module's study names and result files: its paper's number
PREFIXES = {"ch01_transitions": "paper1", "ch02_normal_forms": "paper2",
            "ch03_quasiperiodic": "paper3", "ch04_discontinuity_control": "paper5",
            "ch05_gait_control": "paper6", "ch06_musculoskeletal": "paper7"}

#: the package whose code :func:`library_digest` hashes
LIBRARY = "walkerlab"

#: folders of a library package that its modules read by path instead of importing (kernel
#: templates, stored gaits): every file in them is part of the digest of any module of the
#: package
DATA_FOLDERS = ("templates", "data")

#: the kinds of package data file :func:`closure_digest` hashes besides ``*.py`` (any other
#: file in a data folder, e.g. an editor's backup, is not part of the library)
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


@lru_cache(maxsize=None)
def library_digest(module: str) -> str:
    """16 hex digits of SHA-256 over the library code chapter module ``module`` runs
    (:func:`closure_digest` of its :func:`import_closure`) and the versions of Python and of
    :data:`DEPENDENCIES` (:func:`dependency_versions`). Docstrings and comments do not count.
    Computed once per process and chapter, for every chapter when ``walkerbook.studies`` is
    imported, so editing the source afterwards (while a notebook or a study runs) does not
    change the key its results are stored under.

    Parameters
    ----------
    module : str
        One of :data:`MODULES`.
    """
    if module not in MODULES:
        raise ValueError(f"unknown chapter module {module!r}; one of {', '.join(MODULES)}")
    versions = json.dumps(dependency_versions(), sort_keys=True)
    closure = import_closure(f"{__name__}.{module}")
    return code_digest(closure_digest(sorted(m for m in closure if _in_library(m))), versions)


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


def _in_library(module: str) -> bool:
    return module == LIBRARY or module.startswith(LIBRARY + ".")


@lru_cache(maxsize=None)
def _source_file(module: str) -> Path | None:
    """The source file of a module or package of an installed top-level package, found on
    disk without importing anything (so no module's code runs), or None."""
    top, *rest = module.split(".")
    try:
        spec = importlib.util.find_spec(top)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    path = Path(list(spec.submodule_search_locations)[0]).joinpath(*rest)
    if (path / "__init__.py").is_file():
        return path / "__init__.py"
    if rest and path.with_suffix(".py").is_file():
        return path.with_suffix(".py")
    return None


@lru_cache(maxsize=None)
def _parsed(module: str):
    """(syntax tree, is a package) of a module's source, or None."""
    path = _source_file(module)
    if path is None:
        return None
    try:
        tree = ast.parse(path.read_text("utf-8"))
    except SyntaxError as exc:
        raise SyntaxError(f"{path} does not parse ({exc}); the study digests hash every "
                          "module the chapters import: fix it") from exc
    return tree, path.name == "__init__.py"


def _absolute(module: str, is_package: bool, level: int, name: str | None) -> str:
    """The absolute module of a relative import ``from <level dots><name> import ...``."""
    if not level:
        return name or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[:len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def _defining_module(module: str, name: str, seen=()) -> str:
    """The module that defines ``name`` as seen from ``module``: the submodule
    ``module.name`` if there is one, else ``module`` if it assigns, defines or star-imports
    it, else (through re-exports such as a package's ``from .sub import name``) the module it
    is imported from."""
    if _source_file(f"{module}.{name}") is not None:
        return f"{module}.{name}"
    parsed = _parsed(module)
    if parsed is None or (module, name) in seen:
        return module
    tree, is_package = parsed
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            source = _absolute(module, is_package, node.level, node.module)
            for alias in node.names:
                if alias.name == "*" or (alias.asname or alias.name) == name:
                    if alias.name == "*":
                        return module
                    return _defining_module(source, alias.name, seen + ((module, name),))
    return module


def _attribute_chains(tree, alias: str) -> tuple[set, bool]:
    """Dotted names ``alias.a.b...`` used in a syntax tree (without ``alias``), and whether
    ``alias`` is also used on its own (passed or stored, so any of its attributes may run)."""
    chains, bases, inner_nodes = set(), set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Attribute):
            inner_nodes.add(id(node.value))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and id(node) not in inner_nodes:
            parts, inner = [], node
            while isinstance(inner, ast.Attribute):
                parts.append(inner.attr)
                inner = inner.value
            if isinstance(inner, ast.Name) and inner.id == alias:
                chains.add(tuple(reversed(parts)))
                bases.add(id(inner))
    bare = any(isinstance(node, ast.Name) and node.id == alias and id(node) not in bases
               for node in ast.walk(tree))
    return chains, bare


def _imports_of(module: str) -> set:
    """The modules whose code ``module`` runs through its imports (anywhere in its code):
    for ``from m import name`` the module defining ``name`` (:func:`_defining_module`), for
    ``import m as alias`` the module defining each ``alias.a.b`` it uses. Only modules of
    the library and of ``walkerbook.studies`` are followed."""
    parsed = _parsed(module)
    if parsed is None:
        return set()
    tree, is_package = parsed
    found = set()

    def follow(name: str) -> bool:
        return _in_library(name) or name.startswith(__name__)

    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            source = _absolute(module, is_package, node.level, node.module)
            if follow(source):
                found.update(_defining_module(source, alias.name) for alias in node.names)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if not follow(alias.name):
                    continue
                if alias.asname is None and "." in alias.name:
                    found.add(alias.name)           # import a.b.c: used as a.b.c.x
                    continue
                chains, bare = _attribute_chains(tree, alias.asname or alias.name)
                for chain in chains:
                    current = alias.name
                    for attr in chain:
                        nxt = _defining_module(current, attr)
                        if nxt == current:
                            break
                        current = nxt
                    found.add(current)
                if bare:
                    found.add(alias.name)
    return found


def import_closure(module: str) -> frozenset:
    """Every module whose code ``module`` can run: itself and, transitively, the modules its
    imports resolve to (:func:`_imports_of`), within the library and the study modules.

    A package's ``__init__`` is part of the closure only when a name used is defined in it
    (importing a submodule runs its package's ``__init__``, but re-exports compute nothing),
    so a chapter that uses the van der Pol model does not depend on the walkers. Code reached
    only through ``importlib`` or by reading a file is not followed: keep such files in a
    package's :data:`DATA_FOLDERS`.
    """
    seen, todo = set(), [module]
    while todo:
        current = todo.pop()
        if current in seen:
            continue
        seen.add(current)
        todo.extend(sorted(_imports_of(current) - seen))
    return frozenset(seen)


def closure_digest(modules) -> str:
    """16 hex digits of SHA-256 over library modules (sorted names), each by its dotted
    name and :func:`normalised_code` (so editing a docstring or a comment does not change
    it), and over the files of the :data:`DATA_FOLDERS` of every package holding one of them
    (by relative path and bytes, text line endings normalised; hidden files, ``__pycache__``,
    other suffixes and broken links are skipped).

    Raises
    ------
    SyntaxError
        If a module does not parse (the message names it).
    """
    h = hashlib.sha256()
    folders = set()
    for module in sorted(modules):
        path = _source_file(module)
        if path is None:
            continue
        _parsed(module)                  # names the file if it does not parse
        h.update(module.encode() + b"\0" + normalised_code(path.read_text("utf-8")).encode() + b"\0")
        folders.add(path.parent)
    for folder in sorted(folders):
        for sub in DATA_FOLDERS:
            for f in sorted((folder / sub).rglob("*")):
                rel = f.relative_to(folder)
                if (not f.is_file() or f.suffix not in (".py",) + DATA_SUFFIXES
                        or any(part.startswith(".") or part == "__pycache__" for part in rel.parts)):
                    continue
                h.update(f"{folder.name}/{rel.as_posix()}".encode() + b"\0" + _file_bytes(f) + b"\0")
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
    return sorted(path for module in MODULES for path in folder.glob(f"{PREFIXES[module]}-*.json")
                  if path.name not in current)


def study_key(studies: dict, digest: Callable, name: str) -> dict:
    """The cache key of study ``name``: its default inputs, the digest of its own code and
    data (``digest(function)``) and the digest of the library code its chapter module runs
    (:func:`library_digest` of the module defining the study's function)."""
    fn, inputs = studies[name]
    module = fn.__module__
    if module == "__main__":                       # python -m walkerbook.studies.<chapter>
        module = sys.modules["__main__"].__spec__.name
    chapter = module.rsplit(".", 1)[-1]
    return dict(inputs, _depends=digest(fn), _library=library_digest(chapter))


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


for _module in MODULES:        # fixed at import (see library_digest)
    library_digest(_module)
