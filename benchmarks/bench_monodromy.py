"""Monodromy benchmark: the Jacobian of a Poincaré map from the variational equations with
saltation matrices against central differences of the map, side by side in one run.

Cases: the simplest walker's heel-strike map at its stable gait, and the 2D walker's half
map at its reference gait (14 of its 18 states free: the variational equations integrate
only those 14 columns), without and with the slope column (the derivative by ``gamma`` a
continuation in slope needs: the walkers have no analytic ``rhs_p``, so that column's
vector field is a central difference). Both models have analytic Jacobians of the
right-hand side, event functions and resets. For each: wall time of one Jacobian by each
method (best of ``--repeat``), their ratio, and the largest difference between the two
Jacobians (with the slope column, over both blocks) and between their multipliers.

It also times the 2D walker's compiled kernels per call (a compiled loop of 20 000 calls
at a state of its gait, best of ``--repeat``): the right-hand side and the Jacobian kernel
that the variational equations call at every stage.

Run:  .venv/bin/python benchmarks/bench_monodromy.py [--repeat 3] [--out build/benchmarks]
Writes ``monodromy.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import walkerlab as wl
from walkerlab.walkers.gaits import load_gait, stride_map

REPO = Path(__file__).resolve().parents[1]


def _cases():
    th, dth = wl.models.GARCIA_FIXED_POINT_0009
    garcia = wl.PoincareMap(wl.models.simplest_walker(), "heelstrike")
    z0 = np.array([th, dth, 2 * th, (1 - np.cos(2 * th)) * dth])
    gait = wl.find_periodic_orbit(garcia, z0)
    rec = load_gait("2d_symmetric")
    half = stride_map(rec.walker(), symmetric=True, reference=np.array(rec.x))
    zh = np.array(rec.x)[half.free]
    return [("simplest walker, heel-strike map", garcia, gait.z, ()),
            ("2D walker, half map", half, zh, ()),
            ("2D walker, half map, with the slope column", half, zh, ("gamma",))]


def _call_loop(kernel):
    """A compiled loop that calls ``kernel(x, s, p, out)`` n times, nudging the state each
    time and summing one output entry, so that no call can be skipped."""
    import numba

    @numba.njit
    def loop(x, s, p, out, n):
        acc = 0.0
        flat = out.reshape(-1)
        for _ in range(n):
            x[0] += 1e-13
            kernel(x, s, p, out)
            acc += flat[-1]
        return acc
    return loop


def _kernel_times(repeat: int, calls: int = 20_000) -> dict:
    """Seconds per call of the 2D walker's right-hand side and Jacobian kernels."""
    rec = load_gait("2d_symmetric")
    w = rec.walker()
    x = np.array(rec.x, dtype=np.float64)
    s = w.consistent_discrete(x)
    p = w.parameter_vector()
    times = {}
    for name, kernel, out in (("rhs", w.rhs, np.empty(w.n)), ("jac", w.jac, np.empty((w.n, w.n)))):
        loop = _call_loop(kernel)
        loop(x.copy(), s, p, out, 10)
        times[name + "_s"] = _best(lambda: loop(x.copy(), s, p, out, calls), repeat)[0] / calls
    return times


def _best(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=str(REPO / "build" / "benchmarks"))
    args = ap.parse_args(argv)
    rows = []
    for name, fmap, z, params in _cases():
        def run(method):
            return fmap.evaluate(z, jacobian=True, params=params, method=method)

        def both(ev):
            return (np.hstack([ev.jacobian, ev.param_jacobian]) if params else ev.jacobian)
        run("analytic")                                       # compile / warm up both paths
        run("fd")
        t_a, ev_a = _best(lambda: run("analytic"), args.repeat)
        t_f, ev_f = _best(lambda: run("fd"), args.repeat)
        mu_a = np.sort_complex(np.linalg.eigvals(ev_a.jacobian))
        mu_f = np.sort_complex(np.linalg.eigvals(ev_f.jacobian))
        rows.append(dict(case=name, dim=fmap.dim, params=list(params), saltation_s=t_a,
                         finite_difference_s=t_f, ratio=t_f / t_a,
                         jacobian_difference=float(np.max(np.abs(both(ev_a) - both(ev_f)))),
                         multiplier_difference=float(np.max(np.abs(mu_a - mu_f))),
                         largest_multiplier=float(np.max(np.abs(mu_a)))))
    kernels = _kernel_times(args.repeat)
    out = dict(cpus=os.cpu_count(), python=platform.python_version(), repeat=args.repeat,
               cases=rows, walker_2d_kernels=kernels)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "monodromy.json").write_text(json.dumps(out, indent=1))
    for r in rows:
        print(f"{r['case']:34s} dim {r['dim']:2d}: saltation {r['saltation_s'] * 1e3:8.1f} ms, "
              f"finite differences {r['finite_difference_s'] * 1e3:8.1f} ms "
              f"(x{r['ratio']:.1f}); Jacobians differ by {r['jacobian_difference']:.1e}, "
              f"multipliers by {r['multiplier_difference']:.1e}")
    print(f"2D walker kernels per call: right-hand side {kernels['rhs_s'] * 1e6:.2f} us, "
          f"Jacobian {kernels['jac_s'] * 1e6:.2f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
