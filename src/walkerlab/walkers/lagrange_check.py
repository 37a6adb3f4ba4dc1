"""An independent derivation of the 2D walker by Lagrange's equations (a cross-check).

Written directly from the geometry — absolute positions of the centres of mass in the
sagittal plane, kinetic and potential energy, generalised forces of the load inputs by
virtual work — without sympy.physics.mechanics, so that it shares nothing with the Kane's
method derivation except the conventions. :func:`compare_with_kane` evaluates both at random
states and inputs.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from .equations import INPUT_NAMES

__all__ = ["lagrange_2d", "compare_with_kane"]

_PARAMS = ("g", "gamma", "m_torso", "m_thigh", "m_shank", "I_torso_y", "I_thigh_y", "I_shank_y",
           "thigh_length", "thigh_cm_z", "shank_cm_x", "shank_cm_z")


def lagrange_2d():
    """Mass matrix and right-hand side of the 2D walker, ``M q'' = rhs``.

    Returns
    -------
    (q, qd, w, params, M, rhs)
        Symbols of the coordinates ``(q1, q3, q6, q7, q8, q9, q10)``, their rates, the load
        inputs, the parameters (name -> symbol) and the two sympy matrices.
    """
    q = sp.symbols("q1 q3 q6 q7 q8 q9 q10", real=True)
    qd = sp.symbols("u1 u3 u6 u7 u8 u9 u10", real=True)
    par = {name: sp.Symbol(name, real=True) for name in _PARAMS}
    w = sp.symbols(" ".join(INPUT_NAMES), real=True)
    wd = dict(zip(INPUT_NAMES, w))
    x, z, q6, q7, q8, q9, q10 = q
    qv, qdv = sp.Matrix(q), sp.Matrix(qd)

    def rot(angle, bx, bz):       # body (bx, bz) rotated about +y (the left-pointing axis)
        return sp.Matrix([bx * sp.cos(angle) + bz * sp.sin(angle),
                          -bx * sp.sin(angle) + bz * sp.cos(angle)])

    hip = sp.Matrix([x, z])
    masses = [(par["m_torso"], par["I_torso_y"], hip, q6)]
    legs = {}
    for side, a, b in (("L", q7, q8), ("R", q9, q10)):
        knee = hip + rot(a, 0, -par["thigh_length"])
        masses.append((par["m_thigh"], par["I_thigh_y"], hip + rot(a, 0, par["thigh_cm_z"]), a))
        masses.append((par["m_shank"], par["I_shank_y"],
                       knee + rot(a + b, par["shank_cm_x"], par["shank_cm_z"]), a + b))
        legs[side] = (knee, a, b)
    gvec = sp.Matrix([par["g"] * sp.sin(par["gamma"]), -par["g"] * sp.cos(par["gamma"])])
    T = sum(m * ((r.jacobian(qv) * qdv).T * (r.jacobian(qv) * qdv))[0] / 2
            + I * (sp.Matrix([ang]).jacobian(qv) * qdv)[0] ** 2 / 2 for m, I, r, ang in masses)
    V = -sum(m * (gvec.T * r)[0] for m, _, r, _ in masses)
    M = sp.hessian(T, qd)
    dTdqd = sp.Matrix([sp.diff(T, v) for v in qd])
    rhs = (-dTdqd.jacobian(qv) * qdv + sp.Matrix([sp.diff(T - V, v) for v in q]))
    grad = lambda e: sp.Matrix([sp.diff(e, v) for v in q])       # noqa: E731
    for side, (knee, a, b) in legs.items():
        F = sp.Matrix([wd[f"F{side}1"], wd[f"F{side}3"]])
        rhs += knee.jacobian(qv).T * F + grad(a + b) * wd[f"M{side}2"]
        tk, th = wd[f"tau_knee_{side}"], wd[f"tau_hip_{side}"]
        rhs += tk * (grad(a) - grad(a + b)) + th * (grad(q6) - grad(a))
    return q, qd, w, par, M, rhs


def compare_with_kane(walker2d, samples: int = 5, seed: int = 0) -> float:
    """Largest difference of the accelerations ``M⁻¹ rhs`` between this derivation and the
    walker's Kane's-method equations, at random states and load inputs."""
    q, qd, w, par, M, rhs = lagrange_2d()
    args = [q, qd, w] + list(par.values())
    fM, frhs = sp.lambdify(args, M), sp.lambdify(args, rhs)
    p = walker2d.parameter_vector()
    pv = [p[walker2d.parameter_index(name)] for name in par]
    rng = np.random.default_rng(seed)
    worst = 0.0
    n = walker2d.nq
    for _ in range(samples):
        qq, uu, ww = rng.normal(size=n) * 0.5, rng.normal(size=n), rng.normal(size=16) * 10
        Mk, fk = np.empty((n, n)), np.empty(n)
        walker2d.equations.mass_forcing(qq, uu, p, ww, Mk, fk)
        Ml = np.array(fM(qq, uu, ww, *pv), dtype=float)
        fl = np.array(frhs(qq, uu, ww, *pv), dtype=float).ravel()
        worst = max(worst, float(np.max(np.abs(np.linalg.solve(Mk, fk) - np.linalg.solve(Ml, fl)))))
    return worst
