"""Walker benchmark: walkerlab against scipy's solve_ivp on a lambdify right-hand side.

The same 2D walker (the equations of :func:`walkerlab.walkers.equations.derive_walker`
turned into numpy functions by ``sympy.lambdify``, the same ground, knee and hip laws), the
same method (Dormand–Prince 5(4): scipy's RK45), the same tolerances, side by side in one
run:

1. one stride of the symmetric gait with every event (scipy: each event terminal, the reset
   applied in Python, integration restarted);
2. the variational equations (state-transition matrix, Jacobian by central differences of
   the right-hand side in both) over an event-free stretch of single support.

Run:  .venv/bin/python benchmarks/bench_walker.py [--out build/benchmarks]
Writes ``walker.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

import walkerlab as wl
from walkerlab.walkers.gaits import load_gait
from walkerlab.walkers.equations import derive_walker
from walkerlab.walkers.model import walker_2d

RTOL, ATOL = 1e-8, 1e-10
REPO = Path(__file__).resolve().parents[1]


class LambdifiedWalker:
    """The 2D walker's right-hand side from lambdified sympy expressions (numpy)."""

    def __init__(self, walker):
        eq = derive_walker("2d")
        pv = walker.parameter_vector()
        subs = {sym: pv[walker.parameter_index(name)] for name, sym in eq.params.items()}
        args = [eq.q, eq.u, eq.w]
        self.M = sp.lambdify(args, eq.mass_matrix.subs(subs), cse=True)
        self.f = sp.lambdify(args, eq.forcing.subs(subs), cse=True)
        self.qdot = sp.lambdify([eq.q, eq.u], eq.qdot.subs(subs), cse=True)
        frames = [sp.Matrix.vstack(eq.knee[s], eq.shank_rotation[s].reshape(9, 1),
                                   eq.knee_velocity[s], eq.shank_omega[s]) for s in "LR"]
        self.frames = sp.lambdify([eq.q, eq.u], sp.Matrix.vstack(*frames).subs(subs), cse=True)
        self.walker = walker
        self.p = pv
        self.foot = pv[walker.equations.FOOT0:walker.equations.FOOT0 + 6].reshape(2, 3)
        P = {k: pv[walker.parameter_index(k)] for k in
             ("k_ground", "c_ground", "c_ground_rebound", "k_ground_t", "c_ground_t", "k_knee",
              "c_knee", "c_hip")}
        self.P = P

    def points(self, x):
        q, u = x[:7], x[7:14]
        fr = np.asarray(self.frames(q, u), dtype=float).ravel()
        out = []
        for side in range(2):
            b = 18 * side
            R = fr[b + 3:b + 12].reshape(3, 3)
            rc = R @ self.foot[side]
            out.append((fr[b:b + 3] + rc, fr[b + 12:b + 15] + np.cross(fr[b + 15:b + 18], rc), rc))
        return out

    def rhs(self, x, s):
        q, u = x[:7], x[7:14]
        qd = np.asarray(self.qdot(q, u), dtype=float).ravel()
        w = np.zeros(16)
        P = self.P
        for side, (pos, vel, rc) in enumerate(self.points(x)):
            if s[side]:
                a = x[14 + 2 * side]
                F = np.array([-P["k_ground_t"] * (pos[0] - x[0] - a) - P["c_ground_t"] * vel[0], 0.0,
                              -P["k_ground"] * pos[2]
                              - (P["c_ground"] if s[side] == 1 else P["c_ground_rebound"]) * vel[2]])
                w[6 * side:6 * side + 3] += F
                w[6 * side + 3:6 * side + 6] += np.cross(rc, F)
        for side, i in ((0, 4), (1, 6)):
            if s[2 + side]:
                w[12 + side] = P["k_knee"] * x[i] + P["c_knee"] * qd[i]
        w[14] = P["c_hip"] * (qd[3] - qd[2])
        w[15] = P["c_hip"] * (qd[5] - qd[2])
        M = np.asarray(self.M(q, u, w), dtype=float)
        f = np.asarray(self.f(q, u, w), dtype=float).ravel()
        out = np.zeros(18)
        out[:7] = qd
        out[7:14] = np.linalg.solve(M, f)
        out[14] = out[16] = -qd[0]
        return out

    def events(self, x, s):
        """Values of the same events as the walkerlab model (nan: undefined in mode s)."""
        pts = self.points(x)
        qd = np.asarray(self.qdot(x[:7], x[7:14]), dtype=float).ravel()
        vals = []
        for side, (pos, vel, _) in enumerate(pts):
            m = s[side]
            vals += [pos[2] if m == 0 else np.nan, vel[2] if m == 1 else np.nan,
                     vel[2] if m == 2 else np.nan, pos[2] if m != 0 else np.nan]
        for side, i in ((0, 4), (1, 6)):
            m = s[2 + side]
            vals += [x[i] if m == 0 else np.nan, np.nan, np.nan, x[i] if m != 0 else np.nan]
        vals += [x[5] - x[3], x[3] - x[5]]
        return np.array(vals)


def scipy_stride(model, walker, x0, s0, t_end):
    """One stride with scipy: every event terminal, resets in Python."""
    directions = np.array([e.direction for e in walker.events[:18]])
    x, s, t, nfev, nev = x0.copy(), s0.copy(), 0.0, 0, 0
    last = None
    while t < t_end - 1e-9:
        vals0 = model.events(x, s)
        funcs = []
        for i in range(18):
            if np.isnan(vals0[i]) or (i == last):
                continue

            def ev(tt, xx, i=i):
                v = model.events(xx, s)[i]
                return -1.0 if np.isnan(v) else v
            ev.terminal, ev.direction, ev.index = True, directions[i], i
            funcs.append(ev)
        sol = solve_ivp(lambda tt, xx: model.rhs(xx, s), (t, t_end), x, method="RK45",
                        rtol=RTOL, atol=ATOL, events=funcs)
        nfev += sol.nfev
        x, t = sol.y[:, -1].copy(), sol.t[-1]
        fired = [f.index for f, te in zip(funcs, sol.t_events) if len(te)]
        if not fired:
            break
        i = fired[0]
        nev += 1
        last = i
        xo, so = walker.g(i, x, s)
        x, s = xo, so
    return t, x, nfev, nev


def scipy_variational(model, x0, s, t_span):
    """The state-transition matrix over an event-free stretch (central-difference Jacobian)."""
    n = x0.size

    def aug(tt, y):
        x = y[:n]
        S = y[n:].reshape(n, n)
        f = model.rhs(x, s)
        J = np.empty((n, n))
        for j in range(n):
            h = 6e-6 * max(abs(x[j]), 1.0)
            e = np.zeros(n)
            e[j] = h
            J[:, j] = (model.rhs(x + e, s) - model.rhs(x - e, s)) / (2 * h)
        return np.concatenate([f, (J @ S).ravel()])
    y0 = np.concatenate([x0, np.eye(n).ravel()])
    sol = solve_ivp(aug, t_span, y0, method="RK45", rtol=RTOL, atol=ATOL)
    return sol.y[n:, -1].reshape(n, n), sol.nfev


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "build" / "benchmarks")
    args = parser.parse_args(argv)
    w = walker_2d()
    rec = load_gait("2d_symmetric")
    x0 = np.array(rec.x)
    s0 = w.consistent_discrete(x0)
    T = 2 * rec.period
    model = LambdifiedWalker(w)
    opts = dict(method="dp5", rtol=RTOL, atol=ATOL, save_steps=False)   # RK45's pair
    wl.integrate(w, x0, T, s0=s0, **opts)                          # warm up
    start = time.perf_counter()
    ours = wl.integrate(w, x0, T, s0=s0, **opts)
    t_ours = time.perf_counter() - start
    start = time.perf_counter()
    t_sp, x_sp, nfev_sp, nev_sp = scipy_stride(model, w, x0, s0, T)
    t_scipy = time.perf_counter() - start
    res = {"rtol": RTOL, "atol": ATOL, "stride": dict(
        walkerlab_s=t_ours, scipy_s=t_scipy, ratio=t_scipy / t_ours,
        walkerlab_rhs=ours.stats["rhs_evaluations"], scipy_rhs=nfev_sp,
        walkerlab_events=len(ours.events), scipy_events=nev_sp,
        final_state_difference=float(np.max(np.abs(ours.x[:14] - x_sp[:14]))))}
    print(f"one stride with events: walkerlab {t_ours * 1e3:.1f} ms, scipy (lambdify) "
          f"{t_scipy:.1f} s -> {t_scipy / t_ours:.0f}x; events {len(ours.events)} vs {nev_sp}, "
          f"final-state difference {res['stride']['final_state_difference']:.1e}")
    # an event-free stretch of single support: find one in our event log
    t_ev = np.concatenate([[0.0], ours.events.t, [T]])
    k = int(np.argmax(np.diff(t_ev)))
    t0, t1 = t_ev[k] + 1e-4, t_ev[k] + min(0.1, 0.5 * (t_ev[k + 1] - t_ev[k]))
    seg0 = wl.integrate(w, x0, t0, s0=s0, **opts)
    xs, ss = seg0.x, seg0.s
    wl.integrate(w, xs, (t0, t1), s0=ss, stm=True, **opts)
    start = time.perf_counter()
    ours_v = wl.integrate(w, xs, (t0, t1), s0=ss, stm=True, **opts)
    tv_ours = time.perf_counter() - start
    start = time.perf_counter()
    S_sp, nfev_v = scipy_variational(model, xs, ss, (t0, t1))
    tv_scipy = time.perf_counter() - start
    res["variational"] = dict(
        interval_s=[float(t0), float(t1)], walkerlab_s=tv_ours, scipy_s=tv_scipy,
        ratio=tv_scipy / tv_ours, stm_difference=float(np.max(np.abs(ours_v.stm - S_sp))),
        events_in_interval=len(ours_v.events))
    print(f"variational equations over {t1 - t0:.3f} s of single support: walkerlab "
          f"{tv_ours * 1e3:.1f} ms, scipy {tv_scipy:.1f} s -> {tv_scipy / tv_ours:.0f}x; STM "
          f"difference {res['variational']['stm_difference']:.1e}")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "walker.json").write_text(json.dumps(res, indent=1))
    print(f"wrote {args.out / 'walker.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
