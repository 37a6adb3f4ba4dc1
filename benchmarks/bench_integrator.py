"""Integrator benchmark: walkerlab against scipy's solve_ivp, side by side in one run.

Same method (Dormand–Prince 5(4), i.e. scipy's RK45; or DOP853), same tolerances, same
events and resets, on two models:

* the simplest walking model (Garcia et al. 1998) over N strides from its stable gait at
  slope 0.009 (heel strike is a terminal event in scipy, after which the reset is applied and
  integration restarts; walkerlab applies the reset inside its loop);
* the bouncing ball on a vibrating table over N impacts.

walkerlab is timed twice in each case, with two event rules:

* its default: every event function sampled at 4 points inside each step, with its time
  derivative, so that two roots in one step and tangential (grazing) contact are found;
* scipy's rule (``samples=1, detect_extrema=False``): the sign of each event function is
  compared at the ends of each step only, as ``solve_ivp`` does. This is the like-for-like
  comparison of the same algorithm; it can miss two roots inside one step, as scipy can.
  Where it does not reach the default's events and final state (the bouncing ball: right
  after an impact its guard starts at zero, and walkerlab arms it only once a sample has seen
  it leave, which the step-end sample alone can miss), its time is not reported.

Also measured: the numba compile time of a cold start (a subprocess with an empty cache)
and the start-up of a second process with the cache warm.

Run:  .venv/bin/python benchmarks/bench_integrator.py [--strides 1000] [--out build/benchmarks]
Writes ``integrator.json`` with every figure and prints a table.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import walkerlab as wl
from walkerlab.models import bouncing_ball, period_one_orbits, simplest_walker

RTOL, ATOL = 1e-10, 1e-12
#: walkerlab's event rules timed (see the module docstring): name -> integrate() options
EVENT_RULES = {"default": {}, "scipy_rule": {"samples": 1, "detect_extrema": False}}
REPO = Path(__file__).resolve().parents[1]


# ---- scipy versions of the same models ---------------------------------------------------

def garcia_scipy(z0, gamma, strides, method):
    def rhs(t, x):
        th, dth, ph, dph = x
        a = math.sin(th - gamma)
        return [dth, a, dph, a + math.sin(ph) * (dth * dth - math.cos(th - gamma))]

    def heelstrike(t, x):            # scipy fires on a start at zero: guard by theta < 0
        return x[2] - 2.0 * x[0] if x[0] < 0.0 else -1.0
    heelstrike.terminal = True
    heelstrike.direction = 1
    x = np.array(z0, dtype=float)
    t, nfev = 0.0, 0
    for _ in range(strides):
        sol = solve_ivp(rhs, (t, t + 20.0), x, method=method, rtol=RTOL, atol=ATOL,
                        events=heelstrike)
        nfev += sol.nfev
        xe = sol.y_events[0][0]
        t = sol.t_events[0][0]
        th, dth = xe[0], xe[1]
        c = math.cos(2 * th)
        x = np.array([-th, c * dth, -2 * th, c * (1 - c) * dth])
    return t, x, nfev


def ball_scipy(x0, p, impacts, method):
    a, omega, r, g = p

    def rhs(t, x):
        return [x[1], -g, omega]

    def impact(t, x):
        return x[0] - a * math.sin(x[2]) if x[1] < a * omega * math.cos(x[2]) else 1.0
    impact.terminal = True
    impact.direction = -1
    x = np.array(x0, dtype=float)
    t, nfev = 0.0, 0
    for _ in range(impacts):
        sol = solve_ivp(rhs, (t, t + 10.0), x, method=method, rtol=RTOL, atol=ATOL,
                        events=impact)
        nfev += sol.nfev
        xe = sol.y_events[0][0]
        t = sol.t_events[0][0]
        sdot = a * omega * math.cos(xe[2])
        x = np.array([xe[0], (1 + r) * sdot - r * xe[1], xe[2]])
    return t, x, nfev


def best_of(fun, repeat):
    times, out = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        out = fun()
        times.append(time.perf_counter() - start)
    return min(times), out


def startup(cache_dir):
    code = ("import time; t0 = time.perf_counter(); import walkerlab as wl; "
            "from walkerlab.models import simplest_walker; w = simplest_walker(); "
            "tr = wl.integrate(w, [0.2, -0.2, 0.4, -0.016], 10.0, terminal='heelstrike'); "
            "print(time.perf_counter() - t0)")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    return time.perf_counter() - start, float(out.stdout.strip())


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strides", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=3, help="walkerlab runs (best of)")
    parser.add_argument("--scipy-fraction", type=float, default=1.0,
                        help="run scipy on this fraction of the strides and scale (it is slow)")
    parser.add_argument("--out", type=Path, default=REPO / "build" / "benchmarks")
    args = parser.parse_args(argv)
    results = {"machine": platform.processor() or platform.machine(),
               "cpus": os.cpu_count(), "python": platform.python_version(),
               "rtol": RTOL, "atol": ATOL, "cases": []}

    walker = simplest_walker()
    th, dth = wl.models.GARCIA_FIXED_POINT_0009
    z0 = [th, dth, 2 * th, (1 - math.cos(2 * th)) * dth]
    ball = bouncing_ball()
    xb = period_one_orbits(0.12, 3 * math.pi, 0.5)[0] + np.array([0.0, 0.05, 0.0])
    n = args.strides
    n_sp = max(1, int(round(n * args.scipy_fraction)))
    cases = [
        ("simplest walker", "strides",
         lambda m, rule: wl.integrate(walker, z0, 40.0 * n, terminal={"heelstrike": n}, method=m,
                                      rtol=RTOL, atol=ATOL, save_steps=False,
                                      raise_on_failure=False, **rule),
         lambda m: garcia_scipy(z0, 0.009, n_sp, m)),
        ("bouncing ball", "impacts",
         lambda m, rule: wl.integrate(ball, xb, 10.0 * n, terminal={"impact": n}, method=m,
                                      rtol=RTOL, atol=ATOL, save_steps=False,
                                      raise_on_failure=False, **rule),
         lambda m: ball_scipy(xb, (0.12, 3 * math.pi, 0.5, 9.81), n_sp, m)),
    ]
    for name, unit, ours, theirs in cases:
        for method, sp_method in (("dp5", "RK45"), ("dop853", "DOP853")):
            timed = {}
            for rule_name, rule in EVENT_RULES.items():
                ours(method, rule)                          # compile / warm up
                timed[rule_name] = best_of(lambda: ours(method, rule), args.repeat)
            t_sp, (t_end_sp, x_sp, nfev_sp) = best_of(lambda: theirs(sp_method), 1)
            t_sp_full = t_sp * n / n_sp
            t_ours, tr = timed["default"]
            t_rule, tr_rule = timed["scipy_rule"]
            if tr.status != "terminal":
                raise RuntimeError(f"{name} {method}: walkerlab's default run ended {tr.status!r}")
            diff = float(np.max(np.abs(tr.x - x_sp))) if n_sp == n else None
            rule_diff = float(np.max(np.abs(tr.x - tr_rule.x)))
            rule_ok = bool(tr_rule.status == "terminal" and rule_diff < 1e-9
                           and tr.occurrences == tr_rule.occurrences)
            row = dict(model=name, method=method, scipy_method=sp_method, count=n, unit=unit,
                       walkerlab_s=t_ours, scipy_s=t_sp_full, scipy_measured_count=n_sp,
                       ratio=t_sp_full / t_ours,
                       walkerlab_scipy_rule_s=t_rule if rule_ok else None,
                       ratio_scipy_rule=t_sp_full / t_rule if rule_ok else None,
                       scipy_rule_status=tr_rule.status, scipy_rule_agrees=rule_ok,
                       walkerlab_rhs=tr.stats["rhs_evaluations"], scipy_rhs=int(nfev_sp * n / n_sp),
                       final_state_difference=diff)
            results["cases"].append(row)
            rule_text = (f"{t_rule * 1e3:8.1f} ms -> {row['ratio_scipy_rule']:6.0f}x" if rule_ok else
                         f"not the default's events (run ended {tr_rule.status!r})")
            print(f"{name:16s} {method:7s} {n} {unit}: walkerlab {t_ours * 1e3:8.1f} ms, "
                  f"scipy {sp_method} {t_sp_full:8.2f} s -> {row['ratio']:6.0f}x; walkerlab with "
                  f"scipy's event rule {rule_text} (RHS {row['walkerlab_rhs']} vs "
                  f"{row['scipy_rhs']}, final-state difference {diff})")

    with tempfile.TemporaryDirectory(prefix="walkerlab-numba-") as cache:
        cold_wall, cold_inner = startup(cache)
        warm_wall, warm_inner = startup(cache)
    results["startup"] = dict(cold_process_s=cold_wall, cold_import_and_first_call_s=cold_inner,
                              cached_process_s=warm_wall,
                              cached_import_and_first_call_s=warm_inner)
    print(f"start-up: cold (compiling) {cold_wall:.1f} s, second process with the cache "
          f"{warm_wall:.2f} s (import + first integration {warm_inner:.2f} s)")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "integrator.json").write_text(json.dumps(results, indent=1))
    print(f"wrote {args.out / 'integrator.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
