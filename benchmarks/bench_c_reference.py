"""C reference benchmark: walkerlab against plain C running the same Runge–Kutta and event loop.

The "close to the limit" reference of the performance chapter. ``c_reference/dp5_events.c``
is a plain C transcription of walkerlab's integrator (Dormand–Prince 5(4) with walkerlab's
step-size control, dense output, event sampling and root refinement, resets inside the
loop) and runs the coefficients of walkerlab's own tableau. The models' right-hand sides
are printed from sympy expressions by sympy's C code printer (with common subexpressions),
compiled with ``gcc -O2`` into ``build/benchmarks/c_reference/`` (one shared library per
model, named by a hash of its sources, so it is rebuilt only when they change) and called
through ctypes. Side by side in one run, best of ``--repeat`` interleaved runs:

* the simplest walker (Garcia et al. 1998) over N strides from its stable gait, with the
  settings of ``bench_integrator.py``, and over one stride per call (what one evaluation of
  its Poincaré map costs);
* the 2D walker over an event-free stretch of single support of the reference gait (the
  stretch ``bench_walker.py`` picks; its events are still monitored), the C side solving
  ``M u' = f`` by Cholesky;
* the 2D walker over one full stride with every contact, knee and section event.

Before timing, the C kernels are checked against walkerlab's at random states, and every
case must reach the same final state (to the tolerances), events and step counts, or the
script fails. Each case also reports where the time goes: per-call costs of the vector
field and of the event functions on both sides, the fixed cost of a call (and the part of
it that numba spends converting the kernels to function values), and the split of each
run into fixed cost, kernels and the stepper's own work. The target is walkerlab within
``TARGET_RATIO`` of C.

Run:  .venv/bin/python benchmarks/bench_c_reference.py [--strides 1000] [--out build/benchmarks]
Writes ``c_reference.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import ctypes
import hashlib
import inspect
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numba as nb
import numpy as np
import sympy as sp
from sympy.codegen.rewriting import create_expand_pow_optimization, optimize
from sympy.printing.c import C99CodePrinter

import walkerlab as wl
from walkerlab.walkers.gaits import load_gait
from walkerlab.hybrid._nrt import borrowed, keep_alive
from walkerlab.hybrid.engine import layout
from walkerlab.hybrid.integrate import kernel_args, terminal_counts
from walkerlab.hybrid.kernel_addresses import addresses_of
from walkerlab.hybrid.kernels import RHS_TYPE
from walkerlab.hybrid.tableaus import tableau
from walkerlab.walkers import equations as weq
from walkerlab.models import simplest_walker
from walkerlab.walkers.model import PARAMETERS, walker_2d
from walkerlab.paths import build_dir

REPO = Path(__file__).resolve().parents[1]
C_SOURCES = Path(__file__).resolve().with_name("c_reference")
GCC_FLAGS = ("-O2", "-shared", "-fPIC")
GARCIA_TOL = dict(rtol=1e-10, atol=1e-12)        # bench_integrator.py
WALKER_TOL = dict(rtol=1e-8, atol=1e-10)         # bench_walker.py
#: the pair the C reference transcribes (walkerlab's walkers default to DOP853: every
#: walkerlab run here names this one)
C_METHOD = "dp5"
#: walkerlab's defaults of the options the C reference takes, read from integrate() itself
WL_DEFAULTS = wl.IntegratorOptions().as_dict()        # walkerlab's defaults, by name
#: the extra counter of the C reference: event-function evaluations
N_EVENT_EVALS = layout.N_ERR_EVENT + 1
#: the target of issue 11: walkerlab within this factor of the C reference
TARGET_RATIO = 1.5


# ---- printing sympy expressions as C ------------------------------------------------------

_EXPAND_POW = create_expand_pow_optimization(4, base_req=lambda base: True)
_PRINTER = C99CodePrinter()


def c_function(name: str, params: list, outputs: list, doc: str) -> str:
    """C source of ``static void name(...)`` evaluating sympy expressions into arrays.

    Parameters
    ----------
    name : str
    params : list of (str, str, list or None)
        ``(C type, argument name, symbols)``: the symbol held by each element of an input
        array (``None`` in the list for unused slots), or ``None`` for an argument that is
        not read symbolically (an output array, an unused input).
    outputs : list of (str, sympy.Matrix)
        Output arrays among ``params``, written in row-major order of the matrix.
    doc : str
        One-line comment above the function.

    Returns
    -------
    str
        The function: each used input element read once into a local, the common
        subexpressions (sympy's ``cse``) evaluated once, integer powers up to 4 written as
        products (as walkerlab's numba printer does).
    """
    rename = {}
    for _, arg, syms in params:
        for k, sym in enumerate(syms or ()):
            if sym is not None:
                rename[sym] = sp.Symbol(f"{arg}_{k}", real=True)
    exprs = [sp.sympify(e).xreplace(rename) for _, mat in outputs for e in mat]
    used = set().union(*(e.free_symbols for e in exprs))
    subs, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("c_"), order="none")
    signature = ", ".join(f"{ctype}{arg}" for ctype, arg, _ in params)
    lines = [f"/* {doc} */", f"static void {name}({signature})", "{"]
    for sym in sorted(used, key=lambda s: s.name):
        arg, k = sym.name.rsplit("_", 1)
        lines.append(f"    const double {sym.name} = {arg}[{k}];")
    for sym, expr in subs:
        lines.append(f"    const double {sym} = {_c_expr(expr)};")
    values = iter(reduced)
    for arg, mat in outputs:
        for k in range(len(mat)):
            lines.append(f"    {arg}[{k}] = {_c_expr(next(values))};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _c_expr(expr) -> str:
    return _PRINTER.doprint(optimize(expr, [_EXPAND_POW]))


# ---- the models as C ------------------------------------------------------------------------

_S_ARG = ("const int64_t *", "s", None)


def _kernel_params(x_syms, p_syms, *outs, event_index=False):
    """Parameters of a model kernel (wl_model.h): ``[i,] x, s, p, outputs...``."""
    head = [("int64_t ", "i", None)] if event_index else []
    return head + [("const double *", "x", x_syms), _S_ARG, ("const double *", "p", p_syms)] \
        + [(ctype, name, None) for ctype, name in outs]


def garcia_source() -> str:
    """C source of the simplest walker (the equations of ``walkerlab.models.garcia``).

    Returns
    -------
    str
        ``rhs``, ``events`` (heel strike and the fall), ``reset`` and ``event_grad``
        (walkerlab's model has an analytic event gradient too) printed from sympy, and the
        model descriptor.
    """
    x = sp.symbols("theta dtheta phi dphi", real=True)
    th, dth, ph, dph = x
    gamma = sp.Symbol("gamma", real=True)
    a = sp.sin(th - gamma)
    f = sp.Matrix([dth, a, dph, a + sp.sin(ph) * (dth ** 2 - sp.cos(th - gamma))])
    h = sp.Matrix([ph - 2 * th, sp.cos(th)])           # heel strike; the fall
    c = sp.cos(2 * th)
    g = sp.Matrix([-th, c * dth, -2 * th, c * (1 - c) * dth])
    out = ("double *", "out")
    grad = h.jacobian(sp.Matrix(x))
    reset_args = _kernel_params(x, [gamma], ("double *", "xo"), ("int64_t *", "so"),
                                event_index=True)
    grad_args = _kernel_params(x, [gamma], out, event_index=True)
    signature = lambda args: ", ".join(f"{ctype}{arg}" for ctype, arg, _ in args)  # noqa: E731
    parts = ["/* The simplest walker (Garcia et al. 1998), generated by bench_c_reference.py. */",
             "#include <math.h>", "#include <stdint.h>", '#include "wl_model.h"', "",
             c_function("rhs", _kernel_params(x, [gamma], out), [("out", f)],
                        "vector field"),
             c_function("events", _kernel_params(x, [gamma], out), [("out", h)],
                        "heel strike: phi - 2 theta; the fall: cos theta"),
             c_function("strike", reset_args, [("xo", g)], "heel strike: the legs swap roles"),
             "/* event 1 (the fall) keeps the state */",
             f"static void reset({signature(reset_args)})",
             "{", "    if (i == 1) {", "        for (int k = 0; k < 4; k++) xo[k] = x[k];",
             "        return;", "    }", "    strike(i, x, s, p, xo, so);", "}", "",
             c_function("strike_grad", grad_args, [("out", grad[0, :])],
                        "gradient of the heel-strike event"),
             c_function("fall_grad", grad_args, [("out", grad[1, :])],
                        "gradient of the fall event"),
             f"static void event_grad({signature(grad_args)})",
             "{", "    if (i == 1) fall_grad(i, x, s, p, out);",
             "    else strike_grad(i, x, s, p, out);", "}", "",
             "const wl_model wl_the_model = {4, 2, 0, rhs, events, reset, event_grad};", ""]
    return "\n".join(parts)


def walker_header_source(variant: str = "2d", points_per_foot: int = 1) -> str:
    """``walker_equations.h``: a walker's equations printed to C from the Kane derivation.

    Parameters
    ----------
    variant : str
        The walker variant of :func:`walkerlab.walkers.equations.derive_walker`.
    points_per_foot : int

    Returns
    -------
    str
        The constants ``NQ``, ``IQk``, ``P_*``, ``FOOT0``, ``POINTS_PER_FOOT`` (the same layout
        as walkerlab's generated module) and the functions ``kinematics``, ``shank_frames``
        and ``mass_forcing`` that ``c_reference/walker_model.c`` calls.
    """
    eq = weq.derive_walker(variant)
    names = [q.name for q in PARAMETERS]
    psyms = [eq.params.get(name) for name in names]
    fr = sp.Matrix.vstack(*[sp.Matrix.vstack(eq.knee[s], eq.shank_rotation[s].reshape(9, 1),
                                             eq.knee_velocity[s], eq.shank_omega[s])
                            for s in "LR"])
    qa = ("const double *", "q", eq.q)
    ua = ("const double *", "u", eq.u)
    pa = ("const double *", "p", psyms)
    lines = [f"/* Equations of the {variant} walker, generated by bench_c_reference.py. */",
             "#include <math.h>", "", f"#define NQ {len(eq.q)}",
             f"#define POINTS_PER_FOOT {points_per_foot}", f"#define FOOT0 {len(names)}"]
    lines += [f"#define IQ{k} {eq.free.index(k) if k in eq.free else -1}"
              for k in (1, 2, 3, 6, 7, 8, 9, 10)]
    lines += [f"#define P_{name.upper()} {i}" for i, name in enumerate(names)]
    lines += ["", c_function("kinematics", [qa, ua, pa, ("double *", "qd", None)],
                             [("qd", eq.qdot)], "kinematic equations q' = K(q) u"),
              c_function("shank_frames", [qa, ua, pa, ("double *", "fr", None)], [("fr", fr)],
                         "per side: knee position, rotation N<-shank (row-major), knee "
                         "velocity, shank angular velocity"),
              c_function("mass_forcing", [qa, ua, pa, ("const double *", "w", eq.w),
                                          ("double *", "M", None), ("double *", "f", None)],
                         [("M", eq.mass_matrix), ("f", eq.forcing)],
                         "mass matrix (row-major) and forcing f0 + B w")]
    return "\n".join(lines)


def _digest(*parts) -> str:
    return hashlib.sha256(json.dumps(parts).encode("utf-8")).hexdigest()[:16]


def c_build_dir() -> Path:
    """Folder of the generated sources and compiled libraries."""
    return build_dir() / "benchmarks" / "c_reference"


def walker_header(variant: str = "2d") -> str:
    """:func:`walker_header_source`, cached on disk under a hash of what determines it."""
    key = _digest(variant, sp.__version__, [q.name for q in PARAMETERS],
                  inspect.getsource(weq), inspect.getsource(walker_header_source),
                  inspect.getsource(c_function), inspect.getsource(_c_expr))
    path = c_build_dir() / f"walker_{variant}_equations_{key}.h"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(walker_header_source(variant), encoding="utf-8")
        os.replace(tmp, path)
    return path.read_text(encoding="utf-8")


def build_library(name: str, sources: dict) -> Path:
    """Compile C sources into ``<build>/benchmarks/c_reference/<name>_<hash>.so``.

    Parameters
    ----------
    name : str
    sources : dict of str to str
        File name -> text; every ``.c`` file is compiled, the headers are included.

    Returns
    -------
    pathlib.Path
        The library; an existing one with the same hash (sources, gcc version, flags) is
        reused.

    Raises
    ------
    RuntimeError
        When gcc fails (its messages attached).
    """
    version = subprocess.run(["gcc", "--version"], capture_output=True, text=True,
                             check=True).stdout.splitlines()[0]
    folder = c_build_dir()
    lib = folder / f"{name}_{_digest(version, GCC_FLAGS, sorted(sources.items()))}.so"
    if lib.is_file():
        return lib
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        for fname, text in sources.items():
            Path(tmp, fname).write_text(text, encoding="utf-8")
        target = Path(tmp, lib.name)
        cmd = ["gcc", *GCC_FLAGS, "-o", str(target)] + sorted(
            str(Path(tmp, f)) for f in sources if f.endswith(".c")) + ["-lm"]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"gcc failed ({' '.join(cmd)}):\n{done.stderr}")
        os.replace(target, lib)
    return lib


def _stepper_sources() -> dict:
    return {f: (C_SOURCES / f).read_text(encoding="utf-8") for f in ("wl_model.h", "dp5_events.c")}


def garcia_library() -> Path:
    """The compiled C reference of the simplest walker."""
    return build_library("garcia", {**_stepper_sources(), "garcia_model.c": garcia_source()})


def walker_library(variant: str = "2d") -> Path:
    """The compiled C reference of a walker (one point per foot)."""
    return build_library(f"walker_{variant}", {
        **_stepper_sources(), "walker_equations.h": walker_header(variant),
        "walker_model.c": (C_SOURCES / "walker_model.c").read_text(encoding="utf-8")})


# ---- the C reference through ctypes -------------------------------------------------------

_F64 = np.ctypeslib.ndpointer(np.float64, flags="C_CONTIGUOUS")
_I64 = np.ctypeslib.ndpointer(np.int64, flags="C_CONTIGUOUS")
STATUS_BAD_INPUT = -6                   # dp5_events.c: unsupported options or no memory
_STATUS_NAMES = {**layout.STATUS_NAMES, STATUS_BAD_INPUT: "bad_input"}


@dataclass
class CRun:
    """The outcome of one C reference integration (the fields mirror walkerlab's Trajectory)."""

    status: str
    t: float
    x: np.ndarray
    s: np.ndarray
    stats: dict
    events_t: np.ndarray
    events_index: np.ndarray
    events_x_after: np.ndarray
    transversality: np.ndarray
    clearance: np.ndarray


class CReference:
    """A compiled C reference: ``dp5_events.c`` linked with one model, loaded by ctypes.

    Parameters
    ----------
    library : path
        A library from :func:`garcia_library` or :func:`walker_library`.
    system : walkerlab.HybridSystem
        The walkerlab model it mirrors (its sizes must match; its state, parameter and
        event layout, directions and defaults are used).
    """

    def __init__(self, library, system):
        self.lib = ctypes.CDLL(str(library))
        sizes = (ctypes.c_int * 3)()
        self.lib.wl_sizes(sizes)
        if tuple(sizes) != (system.n, system.m, len(system.discrete_vector(None))):
            raise ValueError(f"C model sizes {tuple(sizes)} do not match {system.name!r}")
        self.system = system
        self.n, self.m, self.nsd = tuple(sizes)
        self.lib.wl_integrate.restype = ctypes.c_int
        for name in ("wl_rhs", "wl_events"):
            getattr(self.lib, name).argtypes = [_F64, _I64, _F64, _F64]
        self.lib.wl_reset.argtypes = [ctypes.c_int64, _F64, _I64, _F64, _F64, _I64]
        tab = tableau("dp5")
        self._tab = [np.ascontiguousarray(tab.A), np.ascontiguousarray(tab.E),
                     np.ascontiguousarray(tab.dense)]
        self._tab_ints = [ctypes.c_int(tab.n_stages), ctypes.c_int(tab.error_order)]
        self._t_out = ctypes.c_double()
        self._allocate(16)

    def _allocate(self, capacity: int):
        """The argument buffers of ``wl_integrate``, with room for ``capacity`` events, and
        their addresses (filled in place and passed as raw pointers: converting 20 arrays
        in every call would cost ctypes more than a short integration)."""
        n, m = self.n, self.m
        self._buf = b = dict(
            x=np.empty(n), s=np.empty(self.nsd, dtype=np.int64),
            p=np.empty(len(self.system.parameter_vector(None))),
            fopts=np.zeros(layout.N_FOPTS),
            iopts=np.zeros(layout.N_IOPTS, dtype=np.int64),
            directions=np.ascontiguousarray(self.system.directions, dtype=np.int64),
            terminal=np.zeros(m, dtype=np.int64), info=np.zeros(N_EVENT_EVALS + 1, np.int64),
            ev_t=np.empty(capacity), ev_i=np.empty(capacity, dtype=np.int64),
            ev_x=np.empty((capacity, n)), ev_tr=np.empty(capacity), clear_v=np.empty(m),
            clear_t=np.empty(m), clear_x=np.empty((m, n)))
        self._capacity = capacity

        def ptr(*names):
            return [ctypes.c_void_p(b[k].ctypes.data) for k in names]
        self._args = (ptr() + [ctypes.c_void_p(a.ctypes.data) for a in self._tab]
                      + self._tab_ints
                      + ptr("x", "s", "p", "fopts", "iopts", "directions", "terminal")
                      + [ctypes.byref(self._t_out)]
                      + ptr("info", "ev_t", "ev_i", "ev_x", "ev_tr", "clear_v", "clear_t",
                            "clear_x"))

    def _vectors(self, x, s, p):
        sysm = self.system
        return (np.array(x, dtype=np.float64), np.array(sysm.discrete_vector(s), dtype=np.int64),
                sysm.parameter_vector(p))

    def f(self, x, s=None, p=None) -> np.ndarray:
        """The C vector field at (x, s, p)."""
        out = np.empty(self.n)
        self.lib.wl_rhs(*self._vectors(x, s, p), out)
        return out

    def h(self, x, s=None, p=None) -> np.ndarray:
        """The C event functions at (x, s, p)."""
        out = np.empty(self.m)
        self.lib.wl_events(*self._vectors(x, s, p), out)
        return out

    def g(self, i: int, x, s=None, p=None):
        """The C reset of event ``i``: (x⁺, s⁺)."""
        xv, sv, pv = self._vectors(x, s, p)
        xo, so = np.empty(self.n), np.empty(self.nsd, dtype=np.int64)
        self.lib.wl_reset(i, xv, sv, pv, xo, so)
        return xo, so

    def integrate(self, x0, t_span, *, s0=None, p=None, terminal=None, rtol=None, atol=None,
                  max_events=None, **options) -> CRun:
        """Integrate like :func:`walkerlab.integrate` (same names, same defaults).

        Supported options: ``max_step, first_step, event_tol, time_tol, simultaneous_tol,
        samples, detect_extrema, max_steps, zeno_dt, zeno_count``; ``terminal`` as in
        walkerlab. The event log has room for ``max_events`` events. Not thread-safe (the
        argument buffers are shared between calls).
        """
        opt = {k: WL_DEFAULTS[k] for k in ("max_step", "first_step", "event_tol", "time_tol",
                                           "simultaneous_tol", "samples", "detect_extrema",
                                           "max_steps", "max_events", "zeno_dt", "zeno_count",
                                           "rtol", "atol")}
        unknown = set(options) - set(opt)
        if unknown:
            raise TypeError(f"the C reference does not support {sorted(unknown)}")
        opt.update(options)
        opt.update({k: v for k, v in (("rtol", rtol), ("atol", atol),
                                      ("max_events", max_events)) if v is not None})
        x, s, p = self._vectors(x0, s0, p)
        t0, t_end = (0.0, float(t_span)) if np.ndim(t_span) == 0 else map(float, t_span)
        time_tol = opt["time_tol"]
        if time_tol is None:                       # walkerlab's default
            time_tol = 4.0 * np.finfo(float).eps * max(1.0, abs(t0), abs(t_end))
        if int(opt["max_events"]) > self._capacity:
            self._allocate(int(opt["max_events"]))
        b = self._buf
        b["x"][:], b["s"][:], b["p"][:] = x, s, p
        for idx, value in ((layout.F_RTOL, opt["rtol"]), (layout.F_ATOL, opt["atol"]),
                           (layout.F_H0, opt["first_step"] or 0.0),
                           (layout.F_HMAX, opt["max_step"]),
                           (layout.F_EVENT_TOL, opt["event_tol"]),
                           (layout.F_TIME_TOL, time_tol),
                           (layout.F_SIMUL_TOL, opt["simultaneous_tol"]),
                           (layout.F_ZENO_DT, opt["zeno_dt"]), (layout.F_T0, t0),
                           (layout.F_TEND, t_end)):
            b["fopts"][idx] = value
        for idx, value in ((layout.I_MAX_STEPS, opt["max_steps"]),
                           (layout.I_MAX_EVENTS, opt["max_events"]),
                           (layout.I_ZENO_COUNT, opt["zeno_count"]),
                           (layout.I_SAMPLES, opt["samples"]),
                           (layout.I_EXTREMA, bool(opt["detect_extrema"]))):
            b["iopts"][idx] = value
        b["terminal"][:] = terminal_counts(self.system, terminal)
        status = self.lib.wl_integrate(*self._args)
        info = b["info"]
        ne = int(info[layout.N_EVENTS])
        stats = dict(steps=int(info[layout.N_STEPS]), accepted=int(info[layout.N_ACCEPTED]),
                     rejected=int(info[layout.N_REJECTED]),
                     rhs_evaluations=int(info[layout.N_RHS]),
                     events=ne, event_evaluations=int(info[N_EVENT_EVALS]))
        return CRun(_STATUS_NAMES[status], self._t_out.value, b["x"].copy(), b["s"].copy(),
                    stats, b["ev_t"][:ne].copy(), b["ev_i"][:ne].copy(), b["ev_x"][:ne].copy(),
                    b["ev_tr"][:ne].copy(), b["clear_v"].copy())


# ---- checks: same kernels, same computation -----------------------------------------------

class MismatchError(AssertionError):
    """The C reference and walkerlab disagree: the benchmark would compare different things."""


def kernel_differences(system, cref: CReference, states, discretes) -> dict:
    """Largest differences of C and walkerlab kernels over states × discrete states.

    Returns
    -------
    dict
        ``rhs``, ``events`` and ``reset``: the largest ``|C − walkerlab| / max(1, |walkerlab|)``
        over all components (events: NaN exactly where walkerlab has NaN, else ``inf``;
        resets: every event, ``inf`` if a discrete state differs).
    """
    worst = dict(rhs=0.0, events=0.0, reset=0.0)

    def rel(a, b):
        return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b)))) if a.size else 0.0
    for x in states:
        for s in discretes:
            worst["rhs"] = max(worst["rhs"], rel(cref.f(x, s), system.f(x, s)))
            hc, hw = cref.h(x, s), system.h(x, s)
            same_nan = np.array_equal(np.isnan(hc), np.isnan(hw))
            ok = ~np.isnan(hw)
            worst["events"] = max(worst["events"], rel(hc[ok], hw[ok]) if same_nan else np.inf)
            for i in range(system.m):
                (xc, sc), (xw, sw) = cref.g(i, x, s), system.g(i, x, s)
                worst["reset"] = max(worst["reset"],
                                     rel(xc, xw) if np.array_equal(sc, sw) else np.inf)
    return worst


def check_kernels(system, cref: CReference, states, discretes, tol: float = 1e-9) -> dict:
    """:func:`kernel_differences`, raising :class:`MismatchError` above ``tol``."""
    diffs = kernel_differences(system, cref, states, discretes)
    bad = {k: v for k, v in diffs.items() if not v <= tol}
    if bad:
        raise MismatchError(f"C kernels of {system.name!r} differ from walkerlab's: {bad}")
    return diffs


def compare_runs(traj, crun: CRun, rtol: float, atol: float) -> dict:
    """How far a C run is from the walkerlab trajectory of the same integration.

    Returns
    -------
    dict
        ``final_state_difference`` (max abs), ``final_state_error`` (the same in units of
        ``atol + rtol |x|``), ``final_time_difference``; over the event log (``inf`` when the logs differ
        in length or events) the largest differences of the event times
        (``event_time_difference``), of the states after the resets
        (``event_state_difference``) and of the transversalities
        (``transversality_difference``); ``same_events``, ``same_status`` and
        ``step_difference`` (relative, steps taken).
    """
    dx = np.abs(crun.x - traj.x)
    ev = traj.events
    same_events = len(ev) == crun.events_t.size and np.array_equal(ev.index, crun.events_index)

    def largest(a, b):
        return float(np.max(np.abs(a - b), initial=0.0)) if same_events else np.inf
    steps_w, steps_c = traj.stats["steps"], crun.stats["steps"]
    return dict(
        final_state_difference=float(np.max(dx)),
        final_state_error=float(np.max(dx / (atol + rtol * np.abs(traj.x)))),
        final_time_difference=abs(crun.t - traj.t),
        event_time_difference=largest(ev.t, crun.events_t),
        event_state_difference=largest(ev.x_after, crun.events_x_after),
        transversality_difference=largest(ev.transversality, crun.transversality),
        same_events=bool(same_events), same_status=traj.status == crun.status,
        step_difference=abs(steps_c - steps_w) / max(steps_w, 1))


def check_runs(traj, crun: CRun, rtol: float, atol: float, state_factor: float = 100.0,
               time_tol: float = 1e-8, step_tol: float = 0.01) -> dict:
    """:func:`compare_runs`, raising :class:`MismatchError` unless the runs agree.

    They agree when the status and the event sequence are the same, event and final times
    within ``time_tol``, the final state within ``state_factor`` tolerance units
    (``atol + rtol |x|``), the states after the resets within as many units of the largest
    of them, and the numbers of steps within ``step_tol`` (relative).
    """
    cmp = compare_runs(traj, crun, rtol, atol)
    x_after = np.max(np.abs(traj.events.x_after), initial=0.0)
    ok = (cmp["same_status"] and cmp["same_events"] and cmp["event_time_difference"] <= time_tol
          and cmp["final_time_difference"] <= time_tol
          and cmp["final_state_error"] <= state_factor
          and cmp["event_state_difference"] <= state_factor * (atol + rtol * x_after)
          and cmp["step_difference"] <= step_tol)
    if not ok:
        raise MismatchError(f"C reference and walkerlab disagree on {traj.system.name!r}: "
                            f"{cmp}; statuses {traj.status!r} / {crun.status!r}, steps "
                            f"{traj.stats['steps']} / {crun.stats['steps']}")
    return cmp


# ---- the cases ----------------------------------------------------------------------------

@dataclass
class Case:
    """One integration run by both sides with the same arguments.

    Attributes
    ----------
    name : str
    system : walkerlab.HybridSystem
    x0 : ndarray
    s0 : ndarray or None
    t_span : (float, float)
    tol : dict
        ``rtol`` and ``atol``.
    options : dict
        Further options given to both (``terminal``, ``max_events``).
    """

    name: str
    system: object
    x0: np.ndarray
    s0: object
    t_span: tuple
    tol: dict
    options: dict
    _integrator: object = field(default=None, repr=False, compare=False)

    def walkerlab(self):
        """The walkerlab run (a Trajectory), through a prepared :class:`walkerlab.Integrator`
        (built on first use), as the C side's argument buffers are prepared once."""
        if self._integrator is None:
            self._integrator = wl.Integrator(self.system, save_steps=False, method=C_METHOD,
                                             **self.tol, **self.options)
        return self._integrator.run(self.x0, self.t_span, s0=self.s0)

    def c(self, cref: CReference) -> CRun:
        """The C reference run."""
        return cref.integrate(self.x0, self.t_span, s0=self.s0, **self.tol, **self.options)


def garcia_case(strides: int) -> Case:
    """The simplest walker over ``strides`` heel strikes from its stable gait at slope 0.009."""
    th, dth = wl.models.GARCIA_FIXED_POINT_0009
    z0 = np.array([th, dth, 2 * th, (1 - math.cos(2 * th)) * dth])
    return Case(f"simplest walker, {strides} stride{'s' if strides > 1 else ''}",
                simplest_walker(), z0, None, (0.0, 40.0 * strides), GARCIA_TOL,
                dict(terminal={"heelstrike": strides}, max_events=strides + 1))


def walker_cases(walker=None) -> tuple[Case, Case]:
    """The 2D walker: (an event-free stretch of single support, one full stride).

    The stride is the reference gait ``2d_symmetric`` over two half periods; the stretch is
    the one ``bench_walker.py`` uses for its variational case: from 0.1 ms after the event
    that starts the longest event-free interval of the stride, half that interval long (at
    most 0.1 s).

    Parameters
    ----------
    walker : WalkerSystem, optional
        The 2D walker (default: a new :func:`walkerlab.walkers.model.walker_2d`).
    """
    w = walker or walker_2d()
    rec = load_gait("2d_symmetric")
    x0 = np.array(rec.x)
    T = 2 * rec.period
    options = dict(max_events=10_000)
    stride = Case("2D walker, one stride with events", w, x0, w.consistent_discrete(x0),
                  (0.0, T), WALKER_TOL, options)
    t_ev = np.concatenate([[0.0], stride.walkerlab().events.t, [T]])
    k = int(np.argmax(np.diff(t_ev)))
    t0, t1 = t_ev[k] + 1e-4, t_ev[k] + min(0.1, 0.5 * (t_ev[k + 1] - t_ev[k]))
    start = wl.integrate(w, x0, t0, s0=stride.s0, save_steps=False, method=C_METHOD,
                         **WALKER_TOL)
    stretch = Case("2D walker, event-free single support", w, start.x, start.s,
                   (float(t0), float(t1)), WALKER_TOL, options)
    return stretch, stride


def garcia_states(count: int, rng) -> list:
    """Random states around the simplest walker's gait (for the kernel checks)."""
    th, dth = wl.models.GARCIA_FIXED_POINT_0009
    return [np.array([th, dth, 2 * th, 0.0]) + rng.normal(0.0, 0.3, 4) for _ in range(count)]


def walker_states(walker, count: int, rng) -> tuple[list, list]:
    """Random states around the 2D reference gait and every discrete state (kernel checks)."""
    x0 = np.array(load_gait("2d_symmetric").x)
    nq = walker.nq
    scale = np.concatenate([np.full(nq, 0.05), np.full(nq, 0.5), np.full(walker.n - 2 * nq, 0.02)])
    states = [x0 + scale * rng.normal(size=walker.n) for _ in range(count)]
    nsd = len(walker.discrete_vector(None))
    discretes = [np.array(np.unravel_index(k, (3,) * nsd), dtype=np.int64)
                 for k in range(3 ** nsd)]
    return states, discretes


# ---- timing, and where the time goes ----------------------------------------------------

_F1, _I1 = nb.types.float64[::1], nb.types.int64[::1]


@nb.njit(nb.void(RHS_TYPE, nb.types.float64[:, ::1], nb.types.int64[:, ::1], _F1, _F1,
                 nb.int64), cache=True)
def _kernel_loop(kernel, X, S, p, out, count):
    """``count`` calls of a kernel passed as a first-class function at the rows of X, S in
    turn, as the integrator calls it (views without reference counting)."""
    Xb, Sb, pb, ob = borrowed(X), borrowed(S), borrowed(p), borrowed(out)
    j = 0
    for _ in range(count):
        kernel(Xb[j], Sb[j], pb, ob)
        j = j + 1 if j + 1 < X.shape[0] else 0
    keep_alive(X, S, p, out)


@nb.njit(nb.float64(nb.int64, nb.int64), cache=True)
def _allocations(count, size):
    """``count`` allocations of a float array of ``size`` (numba's reference-counted heap)."""
    acc = 0.0
    for k in range(count):
        a = np.empty(size)
        a[0] = k
        acc += a[0]
    return acc


def _calls(fun, count: int):
    """A function that calls ``fun`` ``count`` times."""
    def run():
        for _ in range(count):
            fun()
    return run


def side_by_side(runs: dict, repeat: int) -> dict:
    """Best seconds per call of each entry, ``repeat`` rounds with all entries interleaved.

    Parameters
    ----------
    runs : dict
        name -> ``(fun, calls)``: ``fun()`` makes ``calls`` calls of what is timed.
    repeat : int
    """
    best = {name: np.inf for name in runs}
    for _ in range(repeat):
        for name, (fun, calls) in runs.items():
            start = time.perf_counter()
            fun()
            best[name] = min(best[name], (time.perf_counter() - start) / calls)
    return best


def loops_for(fun, seconds: float = 0.3) -> int:
    """Calls of ``fun`` per timing so that one timing lasts about ``seconds``."""
    start = time.perf_counter()
    fun()
    return max(1, math.ceil(seconds / max(time.perf_counter() - start, 1e-9)))


def cost_probes(case: Case, cref: CReference, kernel_calls: int = 200_000,
                run_calls: int = 300, allocations: int = 100_000, n_states: int = 256) -> dict:
    """Timed entries (for :func:`side_by_side`) of the per-call costs on both sides.

    ``rhs_*``, ``events_*``: one call of the vector field or of the event functions, through
    a function pointer in a compiled loop (numba: the kernel as a first-class function
    value, as the integrator calls it; C: ``wl_kernel_loop``) over up to ``n_states`` states
    of walkerlab's step record of the case, in turn.
    ``call_*``: a run over 1 µs from the case's start (one step): the fixed cost of a call
    through ``walkerlab.integrate`` and through the ctypes wrapper. ``kernel_arguments``:
    what passing the nine kernels costs ``integrate`` (looking up the model's kernel
    addresses, :func:`walkerlab.hybrid.kernel_addresses.addresses_of`).
    ``allocation``: one array allocation and release in compiled code (the walker kernels
    allocate their work arrays in every call).
    """
    system = case.system
    rec = wl.integrate(system, case.x0, case.t_span, s0=case.s0, save_steps=True,
                       method=C_METHOD, **case.tol, **case.options)
    pick = np.unique(np.linspace(0, rec.steps_t.size - 1, n_states).astype(int))
    X = np.ascontiguousarray(rec.steps_x[pick])
    S = np.ascontiguousarray(rec.steps_s[pick], dtype=np.int64)
    p = system.parameter_vector(None)
    c_loop = cref.lib.wl_kernel_loop
    c_loop.argtypes = [ctypes.c_int, ctypes.c_int64, _F64, _I64, _F64, _F64, ctypes.c_int64]
    rhs_out, ev_out = np.empty(system.n), np.empty(system.m)
    one_step = Case("one step", system, case.x0, case.s0,
                    (case.t_span[0], case.t_span[0] + 1e-6), case.tol, case.options)
    kernels, _ = kernel_args(system)
    return {
        "rhs_walkerlab": (lambda: _kernel_loop(system.rhs, X, S, p, rhs_out, kernel_calls),
                          kernel_calls),
        "rhs_c": (lambda: c_loop(0, len(X), X, S, p, rhs_out, kernel_calls), kernel_calls),
        "events_walkerlab": (lambda: _kernel_loop(system.events_kernel, X, S, p, ev_out,
                                                  kernel_calls), kernel_calls),
        "events_c": (lambda: c_loop(1, len(X), X, S, p, ev_out, kernel_calls), kernel_calls),
        "call_walkerlab": (_calls(one_step.walkerlab, run_calls), run_calls),
        "call_c": (_calls(lambda: one_step.c(cref), run_calls), run_calls),
        "kernel_arguments": (_calls(lambda: addresses_of(system, kernels), run_calls),
                             run_calls),
        "allocation": (lambda: _allocations(allocations, 36), allocations),
    }


def time_split(row: dict, cost: dict) -> dict:
    """Each side's time of a case split into the fixed cost of a call, the vector field, the
    event functions and the rest (the stepper's own arithmetic and bookkeeping): counts times
    the per-call costs. An estimate: kernels called in a tight loop run warmer than inside
    the integrator, and the timings are noisy on a shared machine.

    Both sides evaluate the event functions equally often (the same algorithm on the same
    steps), so the C side's count serves for both.
    """
    split = {}
    for side in ("walkerlab", "c"):
        parts = dict(fixed=cost[f"call_{side}"],
                     rhs=row[f"{side}_rhs"] * cost[f"rhs_{side}"],
                     events=row["c_event_evaluations"] * cost[f"events_{side}"])
        parts["rest"] = row[f"{side}_s"] - sum(parts.values())
        split[side] = parts
    return split


def run_case(case: Case, cref: CReference, repeat: int) -> dict:
    """Check that both sides agree on ``case``, then time them and the per-call costs side
    by side (interleaved, best of ``repeat``)."""
    traj, crun = case.walkerlab(), case.c(cref)
    agreement = check_runs(traj, crun, **case.tol)
    loops = loops_for(case.walkerlab)
    probes = cost_probes(case, cref)
    for fun, _ in probes.values():                   # compile and warm up
        fun()
    best = side_by_side({"walkerlab": (_calls(case.walkerlab, loops), loops),
                         "c": (_calls(lambda: case.c(cref), loops), loops), **probes}, repeat)
    row = dict(case=case.name, walkerlab_s=best["walkerlab"], c_s=best["c"],
               ratio=best["walkerlab"] / best["c"],
               walkerlab_rhs=traj.stats["rhs_evaluations"], c_rhs=crun.stats["rhs_evaluations"],
               walkerlab_steps=traj.stats["steps"], c_steps=crun.stats["steps"],
               walkerlab_accepted=traj.stats["accepted"], c_accepted=crun.stats["accepted"],
               events=len(traj.events), c_event_evaluations=crun.stats["event_evaluations"],
               t_span=list(case.t_span), loops=loops, repeat=repeat, **agreement)
    row["per_call_s"] = {name: best[name] for name in probes}
    row["time_split_s"] = time_split(row, row["per_call_s"])
    return row


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strides", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=3, help="interleaved rounds (best of)")
    parser.add_argument("--out", type=Path, default=REPO / "build" / "benchmarks")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(11)
    results = {"machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
               "python": platform.python_version(), "gcc_flags": list(GCC_FLAGS),
               "load_average_start": list(os.getloadavg()), "target_ratio": TARGET_RATIO,
               "cases": [], "kernel_checks": {}}

    garcia = garcia_case(args.strides)
    c_garcia = CReference(garcia_library(), garcia.system)
    results["kernel_checks"]["simplest walker"] = check_kernels(
        garcia.system, c_garcia, garcia_states(50, rng), [None])
    stretch, stride = walker_cases()
    c_walker = CReference(walker_library(), stride.system)
    results["kernel_checks"]["2D walker"] = check_kernels(
        stride.system, c_walker, *walker_states(stride.system, 4, rng))
    print("kernel checks (max relative difference C vs walkerlab):", results["kernel_checks"])

    print(f"{'case':40s} {'walkerlab':>11s} {'C':>11s} {'ratio':>6s} {'RHS wl/C':>15s} "
          f"{'steps wl/C':>15s} {'events':>6s} {'final diff':>9s}")
    one_stride = garcia_case(1)                     # what one Poincaré-map evaluation costs
    for case, cref in ((garcia, c_garcia), (one_stride, c_garcia), (stretch, c_walker),
                       (stride, c_walker)):
        row = run_case(case, cref, args.repeat)
        row["within_target"] = row["ratio"] <= TARGET_RATIO
        results["cases"].append(row)
        print(f"{row['case']:40s} {row['walkerlab_s'] * 1e3:8.3f} ms {row['c_s'] * 1e3:8.3f} ms "
              f"{row['ratio']:6.2f} {row['walkerlab_rhs']:>7d}/{row['c_rhs']:<7d} "
              f"{row['walkerlab_steps']:>7d}/{row['c_steps']:<7d} {row['events']:6d} "
              f"{row['final_state_difference']:9.1e}")
    print("\nwhere the time goes (per call, walkerlab / C; then ms per run: counts x costs)")
    for row in results["cases"]:
        pc = row["per_call_s"]
        print(f"{row['case']}: rhs {pc['rhs_walkerlab'] * 1e9:.0f} / {pc['rhs_c'] * 1e9:.0f} ns, "
              f"events {pc['events_walkerlab'] * 1e9:.0f} / {pc['events_c'] * 1e9:.0f} ns, "
              f"one-step run {pc['call_walkerlab'] * 1e6:.0f} / {pc['call_c'] * 1e6:.0f} us; "
              f"passing the kernels {pc['kernel_arguments'] * 1e6:.0f} us, one allocation "
              f"{pc['allocation'] * 1e9:.0f} ns")
        for side, parts in row["time_split_s"].items():
            print(f"    {side:9s} " + ", ".join(f"{k} {v * 1e3:.3f}" for k, v in parts.items()))
    results["load_average_end"] = list(os.getloadavg())
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "c_reference.json").write_text(json.dumps(results, indent=1))
    print(f"wrote {args.out / 'c_reference.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
