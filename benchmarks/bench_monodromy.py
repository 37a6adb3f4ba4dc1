"""Monodromy benchmark: the Jacobian of a Poincaré map from the variational equations with
saltation matrices against central differences of the map, side by side in one run.

Cases: the simplest walker's heel-strike map at its stable gait, and the 2D walker's half
map at its reference gait (14 of its 18 states free: the variational equations integrate
only those 14 columns). Both models have analytic Jacobians of the right-hand side, event
functions and resets. For each: wall time of one Jacobian by each method (best of
``--repeat``), their ratio, and the largest difference between the two Jacobians and
between their multipliers.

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
    return [("simplest walker, heel-strike map", garcia, gait.z),
            ("2D walker, half map", half, np.array(rec.x)[half.free])]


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
    for name, fmap, z in _cases():
        fmap.evaluate(z, jacobian=True)                       # compile / warm up both paths
        fmap.evaluate(z, jacobian=True, method="fd")
        t_a, ev_a = _best(lambda: fmap.evaluate(z, jacobian=True), args.repeat)
        t_f, ev_f = _best(lambda: fmap.evaluate(z, jacobian=True, method="fd"), args.repeat)
        mu_a = np.sort_complex(np.linalg.eigvals(ev_a.jacobian))
        mu_f = np.sort_complex(np.linalg.eigvals(ev_f.jacobian))
        rows.append(dict(case=name, dim=fmap.dim, saltation_s=t_a, finite_difference_s=t_f,
                         ratio=t_f / t_a,
                         jacobian_difference=float(np.max(np.abs(ev_a.jacobian - ev_f.jacobian))),
                         multiplier_difference=float(np.max(np.abs(mu_a - mu_f))),
                         largest_multiplier=float(np.max(np.abs(mu_a)))))
    out = dict(cpus=os.cpu_count(), python=platform.python_version(), repeat=args.repeat,
               cases=rows)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "monodromy.json").write_text(json.dumps(out, indent=1))
    for r in rows:
        print(f"{r['case']:34s} dim {r['dim']:2d}: saltation {r['saltation_s'] * 1e3:8.1f} ms, "
              f"finite differences {r['finite_difference_s'] * 1e3:8.1f} ms "
              f"(x{r['ratio']:.1f}); Jacobians differ by {r['jacobian_difference']:.1e}, "
              f"multipliers by {r['multiplier_difference']:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
