"""Code generation: sympy expressions -> numba source, cached on disk by a hash of the model.

A generated module is plain Python source with ``@numba.njit(cache=True)`` functions. Each
function unpacks the symbols it needs from its array arguments, evaluates the common
subexpressions (sympy's ``cse``) once, and writes its outputs into output arrays. Modules
live in ``<build>/generated/`` (or ``$WALKERLAB_GENERATED_DIR``) under a name that contains
the hash of everything that determines them, so a derivation runs once per change and a
second process imports the cached file (and numba's cached machine code) directly.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from ..errors import ModelError
from ..paths import build_dir

#: the first line of every generated module: the SHA-256 of the rest of the file
DIGEST_PREFIX = "# walkerlab-source-sha256: "

__all__ = ["GeneratedFunction", "generate_source", "load_cached_module", "instantiate", "generated_dir",
           "CodegenTimes"]


@dataclass
class GeneratedFunction:
    """One numba function to generate.

    Attributes
    ----------
    name : str
    inputs : list of (str, list of sympy.Symbol)
        Array arguments and the symbol held by each element (``None`` for unused slots).
    outputs : list of (str, sympy.Matrix)
        Output arrays (written in row-major order of the matrix).
    doc : str
    """

    name: str
    inputs: list
    outputs: list
    doc: str = ""


@dataclass
class CodegenTimes:
    """Wall times (s) of the steps that produced a module (zero when it came from the cache)."""

    derivation: float = 0.0
    generation: float = 0.0
    cached: bool = False
    extra: dict = field(default_factory=dict)


class _Printer(PythonCodePrinter):
    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 1 < abs(int(exp)) <= 4:
            term = "*".join([f"({self._print(base)})"] * abs(int(exp)))
            return term if exp > 0 else f"1.0/({term})"
        return super()._print_Pow(expr, rational)


def _function_source(fn: GeneratedFunction) -> str:
    printer = _Printer({"fully_qualified_modules": True, "standard": "python3"})
    exprs = [e for _, mat in fn.outputs for e in mat]
    used = set().union(*[e.free_symbols for e in exprs]) if exprs else set()
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x_"), order="none")
    args = [name for name, _ in fn.inputs] + [name for name, _ in fn.outputs]
    lines = [f"@numba.njit(cache=True)", f"def {fn.name}({', '.join(args)}):"]
    lines.append(f'    """{fn.doc}"""' if fn.doc else '    """Generated."""')
    for name, syms in fn.inputs:
        for k, s in enumerate(syms):
            if s is not None and s in used:
                lines.append(f"    {printer.doprint(s)} = {name}[{k}]")
    for sym, expr in subs:
        lines.append(f"    {printer.doprint(sym)} = {printer.doprint(expr)}")
    k = 0
    for name, mat in fn.outputs:
        rows, cols = mat.shape
        for r in range(rows):
            for c in range(cols):
                idx = f"{r}" if cols == 1 else f"{r}, {c}"
                lines.append(f"    {name}[{idx}] = {printer.doprint(reduced[k])}")
                k += 1
    return "\n".join(lines) + "\n"


def generate_source(functions: Sequence[GeneratedFunction], header: str,
                    constants: dict | None = None) -> str:
    """Python source of a module with the given numba functions and constants."""
    parts = [f'"""{header}"""', "", "import math", "", "import numba", ""]
    for key, value in (constants or {}).items():
        parts.append(f"{key} = {value!r}")
    parts.append("")
    for fn in functions:
        parts.append("")
        parts.append(_function_source(fn))
    return "\n".join(parts)


def generated_dir() -> Path:
    """Folder of generated modules: ``$WALKERLAB_GENERATED_DIR`` or ``<build>/generated``."""
    env = os.environ.get("WALKERLAB_GENERATED_DIR")
    return Path(env) if env else build_dir() / "generated"


def _import(path: Path, module_name: str):
    if module_name in sys.modules:
        return sys.modules[module_name]
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    spec.loader.exec_module(module)
    return module


def load_cached_module(stem: str, key: str, build: Callable[[], str]) -> tuple[object, float, bool]:
    """Import the module ``<stem>_<hash(key)>``, generating its source with ``build`` if absent.

    Parameters
    ----------
    stem : str
        Readable part of the module name.
    key : str
        Everything that determines the source (derivation code, variant, versions).
    build : callable
        Returns the module source; called only when the cache has no such module.

    Returns
    -------
    (module, seconds spent in ``build``, whether it came from the cache)

    Raises
    ------
    ModelError
        A cached module whose content does not match the digest on its first line (edited
        or damaged): the message names the file to delete.
    """
    # the format tag keeps files of the earlier format (without the digest line) from
    # being looked up
    digest = hashlib.sha256((key + "\0digest-line-v1").encode("utf-8")).hexdigest()[:16]
    name = f"{stem}_{digest}"
    folder = generated_dir()
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.py"
    seconds, cached = 0.0, path.is_file()
    if not cached:
        start = time.perf_counter()
        source = build()
        seconds = time.perf_counter() - start
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(f"{DIGEST_PREFIX}{_source_digest(source)}\n{source}")
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    elif name not in sys.modules:
        _check_generated(path)
    return _import(path, name), seconds, cached


def _source_digest(source: str) -> str:
    return hashlib.sha256(source.encode("utf-8")).hexdigest()


def _check_generated(path: Path) -> None:
    """Raise ModelError unless the file's first line is the digest of the rest."""
    head, _, body = path.read_text("utf-8").partition("\n")
    if not head.startswith(DIGEST_PREFIX) or head[len(DIGEST_PREFIX):] != _source_digest(body):
        raise ModelError(f"generated module {path} does not match its digest (first line): it "
                         "was edited or damaged; delete it, and it is generated again")


def instantiate(template: Path, stem: str, modules: dict, key: str = ""):
    """Instantiate a kernel template against generated modules, and import it (cached).

    A template is a Python file that imports from placeholders (``from __EQUATIONS__ import
    ...``); each placeholder ``__NAME__`` is replaced by the name of ``modules[NAME]``, and
    the result is loaded with :func:`load_cached_module`, keyed on the instantiated source,
    the modules' names and ``key``.

    Parameters
    ----------
    template : pathlib.Path
        The template file (read as text; templates are never imported themselves).
    stem : str
        Readable part of the generated module's name.
    modules : dict
        Placeholder name (without the underscores) -> the module to import from instead, in
        the order their names enter the cache key.
    key : str
        Anything else the instantiated code depends on (e.g. the source of a module whose
        functions it calls).

    Returns
    -------
    module
    """
    source = template.read_text("utf-8")
    for placeholder, module in modules.items():
        source = source.replace(f"from __{placeholder}__ import", f"from {module.__name__} import")
    names = "".join(module.__name__ for module in modules.values())
    module, _, _ = load_cached_module(stem, source + names + key, lambda: source)
    return module
