"""Sweep throughput: one parameter study with 1 and 2 workers, side by side in one run.

The study is a brute-force basin slice of the simplest walker (Garcia et al. 1998): for each
initial condition (stance angle, stance rate) on a grid, take up to ``--strides`` strides of
the heel-strike map and report where it ends (or that it fell). Both runs use local worker
processes (``executor="processes"``), so the worker start-up (spawn, import, numba cache
load) is included, as a user sees it; the serial in-process run is the reference for the
results (all three must agree bit for bit).

Parallel efficiency = t(1 worker) / (2 · t(2 workers)); the target is at least 0.85. The
fixed start-up of a run (workers spawned, walkerlab imported, the compiled model loaded) is
measured separately, and the efficiency is also reported without it.

Run:  .venv/bin/python benchmarks/bench_sweep.py [--n 60] [--out build/benchmarks]
Writes ``sweep.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import walkerlab as wl
from walkerlab.sweep import grid, sweep

REPO = Path(__file__).resolve().parents[1]


@functools.lru_cache(maxsize=None)
def _stride_map():
    return wl.PoincareMap(wl.models.simplest_walker(), "heelstrike")


def strides_from(theta, dtheta, strides):
    """Up to ``strides`` heel-strike-map iterates from (θ, θ̇); NaN once the walker falls."""
    pmap = _stride_map()
    z = np.array([theta, dtheta, 2 * theta, (1 - np.cos(2 * theta)) * dtheta])
    for k in range(strides):
        try:
            z = pmap(z)
        except wl.WalkerlabError:
            return {"fell_at": k, "z": np.full(4, np.nan)}
    return {"fell_at": -1, "z": z}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=60, help="grid points per axis")
    ap.add_argument("--strides", type=int, default=40)
    ap.add_argument("--out", default=str(REPO / "build" / "benchmarks"))
    args = ap.parse_args(argv)
    th0, dth0 = wl.models.GARCIA_FIXED_POINT_0009
    pts = grid(theta=np.linspace(th0 - 0.05, th0 + 0.05, args.n),
               dtheta=np.linspace(dth0 - 0.05, dth0 + 0.05, args.n))
    kw = {"strides": args.strides}
    times, results = {}, {}
    for label, options in (("serial", dict(executor="serial")),
                           ("1 worker", dict(executor="processes", workers=1)),
                           ("2 workers", dict(executor="processes", workers=2))):
        t0 = time.perf_counter()
        results[label] = sweep(strides_from, pts, kwargs=kw, progress=False, chunk_size=8,
                               **options)
        times[label] = time.perf_counter() - t0
    same = all(np.array_equal(results[k]["z"], results["serial"]["z"], equal_nan=True)
               for k in results)
    eff = times["1 worker"] / (2 * times["2 workers"])
    # the fixed cost of a run: start the workers, import, load the compiled model (a sweep
    # of one zero-stride point per worker)
    startup = {}
    for label, workers in (("1 worker", 1), ("2 workers", 2)):
        t0 = time.perf_counter()
        sweep(strides_from, list(pts.points[:workers]), kwargs={"strides": 0}, progress=False,
              executor="processes", workers=workers, chunk_size=1)
        startup[label] = time.perf_counter() - t0
    steady = (times["1 worker"] - startup["1 worker"]) / (
        2 * (times["2 workers"] - startup["2 workers"]))
    out = dict(measured=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
               cpu=platform.processor() or platform.machine(), python=platform.python_version(),
               points=len(pts), strides=args.strides, cpus=os.cpu_count(), seconds=times,
               points_per_second={k: len(pts) / v for k, v in times.items()},
               parallel_efficiency=eff, startup_seconds=startup,
               parallel_efficiency_after_startup=steady, identical=bool(same),
               walkers_standing=int(np.sum(results["serial"]["fell_at"] < 0)))
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "sweep.json").write_text(json.dumps(out, indent=1))
    print(f"{len(pts)} points x {args.strides} strides on {os.cpu_count()} CPUs")
    for k, v in times.items():
        print(f"  {k:10s} {v:7.2f} s  {len(pts) / v:7.1f} points/s")
    print(f"  parallel efficiency (1 -> 2 workers): {eff:.3f}; identical results: {same}")
    print(f"  start-up of the workers: {startup['1 worker']:.2f} s (1), {startup['2 workers']:.2f} s "
          f"(2); efficiency without it: {steady:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
