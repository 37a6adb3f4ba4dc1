"""The five-body walker by Kane's method (thesis section 3.3), with sympy.physics.mechanics.

One derivation serves every walker of the family; a variant is a set of *fixed*
coordinates (2D walker: no lateral translation, roll or heading; planar walker: no roll,
heading held at a parameter), everything else is parameters.

Conventions (thesis 3.3.1). Inertial frame N: ``n1`` down the fall line, ``n2`` across the
slope (to the walker's left), ``n3`` normal to the ground (up); gravity is
``g (sin γ n1 − cos γ n3)``. Torso reference point (the hip centre, which is also the torso's
centre of mass) at ``q1 n1 + q2 n2 + q3 n3``. The torso orientation is the sequence of simple
rotations ``{n, t¹, 1, q4}`` (roll), ``{t¹, t², 3, q5}`` (heading), ``{t², t, 2, q6}`` (pitch
about the hip line). Hips are hinges about ``t²₂``: left thigh ``{t², uᴸ, 2, q7}``, left
shank ``{uᴸ, lᴸ, 2, q8}``, right ``q9``, ``q10``; all angles follow the right-hand rule
about ``t²₂`` (pointing left), so a positive hip angle swings the foot *backwards* and a
positive knee angle is flexion (``q8 ≤ 0`` is hyperextension). Generalised speeds:
``v_T = u1 n1 + u2 n2 + u3 n3``, ``ω_T = u4 t²₁ + u6 t²₂ + u5 t²₃``, ``u7..u10`` the joint
rates. Body frames: x fore-aft, y lateral (the hinge axis), z along the limb / up.

Applied loads enter as *inputs* ``w`` so that the generated equations are
``M(q) u' = f0(q, u) + B(q) w``: the resultant ground force on each shank (applied at its knee
point, N components) and the resultant moment about the knee (N components), the knee torque
of each leg (``+τ`` on the thigh, ``−τ`` on the shank about ``t²₂``) and the hip-damper torque
of each leg (``+τ`` on the torso, ``−τ`` on the thigh). The force laws are evaluated
numerically by the model kernels (:mod:`walkerlab.walkers.model`).

Articulated feet and a torso offset (paper 7, :mod:`walkerlab.walkers.musculoskeletal`).
``derive_walker(variant, feet=True)`` adds, per leg, a foot body hinged to the shank at the
ankle point ``ankle_x s_x + ankle_z s_z`` (shank frame, from the knee) about the shank's
``y`` axis: left ``{lᴸ, fᴸ, 2, q11}``, right ``{lᴿ, fᴿ, 2, q12}`` (a positive angle turns the
toe down: plantarflexion), speeds ``u11, u12`` the ankle rates. The ground resultants then act
on the foot at its ankle point, and two more inputs follow, the ankle torques (``+τ`` on the
shank, ``−τ`` on the foot about ``t²₂``). ``torso_offset=True`` moves the torso's centre of
mass to ``torso_cm_x t_x + torso_cm_z t_z`` from the hip centre (without it the torso is a
flywheel about the hip line). Both options only add bodies, loads and coordinates: the
equations of the options' default (``False``) are those of the passive walkers, unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
import sympy.physics.mechanics as me

__all__ = ["WalkerEquations", "derive_walker", "GEOMETRY_SYMBOLS", "FOOT_SYMBOLS",
           "TORSO_OFFSET_SYMBOLS", "VARIANT_FIXED", "INPUT_NAMES", "FOOT_INPUT_NAMES"]

#: names of the symbolic parameters of the derivation (a subset of the model's parameters)
GEOMETRY_SYMBOLS = ("g", "gamma", "m_torso", "m_thigh", "m_shank",
                    "I_torso_x", "I_torso_y", "I_torso_z", "I_thigh_x", "I_thigh_y", "I_thigh_z",
                    "I_shank_x", "I_shank_y", "I_shank_z", "thigh_length", "thigh_cm_z",
                    "shank_cm_x", "shank_cm_z", "hip_half_width", "heading")

#: extra parameters of the articulated feet (``feet=True``)
FOOT_SYMBOLS = ("m_foot", "I_foot_x", "I_foot_y", "I_foot_z", "ankle_x", "ankle_z",
                "foot_cm_x", "foot_cm_z")

#: extra parameters of the torso's centre-of-mass offset (``torso_offset=True``)
TORSO_OFFSET_SYMBOLS = ("torso_cm_x", "torso_cm_z")

#: coordinates held fixed by each variant (1-based thesis numbering -> value)
VARIANT_FIXED = {
    "2d": {2: 0, 4: 0, 5: 0},
    "planar": {4: 0, 5: "heading"},
    "3d": {},
}

#: order of the input vector w
INPUT_NAMES = ("FL1", "FL2", "FL3", "ML1", "ML2", "ML3", "FR1", "FR2", "FR3", "MR1", "MR2", "MR3",
               "tau_knee_L", "tau_knee_R", "tau_hip_L", "tau_hip_R")

#: inputs appended with articulated feet
FOOT_INPUT_NAMES = ("tau_ankle_L", "tau_ankle_R")


@dataclass
class WalkerEquations:
    """The symbolic equations of one walker variant (plain symbols, no functions of time).

    Attributes
    ----------
    variant : str
    free : tuple of int
        Thesis numbers (1..10) of the free coordinates, in state order.
    q, u : list of sympy.Symbol
        Free coordinates and speeds.
    params : dict
        Parameter name -> Symbol.
    w : list of sympy.Symbol
        The inputs (see :data:`INPUT_NAMES`).
    mass_matrix : sympy.Matrix
    forcing : sympy.Matrix
        ``f0 + B w``.
    qdot : sympy.Matrix
        The kinematic differential equations ``q' = K(q) u``.
    knee, shank_rotation, knee_velocity, shank_omega : dict side -> sympy.Matrix
        Knee position (N components), rotation matrix N <- shank, knee velocity and shank
        angular velocity (N components), for ``side`` in ``("L", "R")``.
    hips : dict side -> sympy.Matrix
        Hip joint positions (N components).
    kinetic, potential : sympy.Expr
        Kinetic energy and gravitational potential energy.
    ankle, foot_rotation, ankle_velocity, foot_omega : dict side -> sympy.Matrix or None
        With ``feet=True``: the ankle position, rotation N <- foot, ankle velocity and foot
        angular velocity (N components); ``None`` otherwise.
    torso_centre : sympy.Matrix or None
        With ``torso_offset=True``: the torso's centre of mass (N components).
    """

    variant: str
    free: tuple
    q: list
    u: list
    params: dict
    w: list
    mass_matrix: sp.Matrix
    forcing: sp.Matrix
    qdot: sp.Matrix
    knee: dict
    shank_rotation: dict
    knee_velocity: dict
    shank_omega: dict
    hips: dict
    kinetic: sp.Expr
    potential: sp.Expr
    ankle: dict | None = None
    foot_rotation: dict | None = None
    ankle_velocity: dict | None = None
    foot_omega: dict | None = None
    torso_centre: sp.Matrix | None = None


def derive_walker(variant: str, feet: bool = False, torso_offset: bool = False) -> WalkerEquations:
    """Derive the equations of motion of a walker variant by Kane's method.

    Parameters
    ----------
    variant : {"2d", "planar", "3d"}
        ``"2d"``: the nominal-plane walker (7 DOF: q1, q3, q6..q10); ``"planar"``: no roll,
        heading fixed at the parameter ``heading`` (8 DOF); ``"3d"``: all 10 DOF (the
        extended 2D walker and the 3D walkers differ from it only in parameters).
    feet : bool
        Articulated feet: an ankle hinge and a foot body per leg (two more coordinates,
        ``q11``, ``q12``, free in every variant), the ground loads on the feet, ankle-torque
        inputs.
    torso_offset : bool
        The torso's centre of mass offset from the hip centre (parameters ``torso_cm_x``,
        ``torso_cm_z``, torso frame).

    Returns
    -------
    WalkerEquations
    """
    if variant not in VARIANT_FIXED:
        raise ValueError(f"unknown walker variant {variant!r}; choose from {sorted(VARIANT_FIXED)}")
    names = GEOMETRY_SYMBOLS + (FOOT_SYMBOLS if feet else ()) + (TORSO_OFFSET_SYMBOLS
                                                                 if torso_offset else ())
    par = {name: sp.Symbol(name, real=True) for name in names}
    fixed_spec = VARIANT_FIXED[variant]
    ncoord = 12 if feet else 10
    free = tuple(i for i in range(1, ncoord + 1) if i not in fixed_spec)
    qs = me.dynamicsymbols(f"q1:{ncoord + 1}")
    us = me.dynamicsymbols(f"u1:{ncoord + 1}")
    t = me.dynamicsymbols._t
    fixed = {qs[i - 1]: (par[v] if isinstance(v, str) else sp.Integer(v))
             for i, v in fixed_spec.items()}
    Q = [fixed.get(qs[i], qs[i]) for i in range(ncoord)]
    qd = [sp.diff(x, t) for x in Q]

    N = me.ReferenceFrame("N")
    T1 = N.orientnew("T1", "Axis", (Q[3], N.x))
    T2 = T1.orientnew("T2", "Axis", (Q[4], T1.z))
    TB = T2.orientnew("TB", "Axis", (Q[5], T2.y))
    frames = {}
    for side, (ih, ik) in (("L", (6, 7)), ("R", (8, 9))):
        U = T2.orientnew("U" + side, "Axis", (Q[ih], T2.y))
        Lw = U.orientnew("S" + side, "Axis", (Q[ik], U.y))
        frames[side] = (U, Lw)

    O = me.Point("O")
    O.set_vel(N, 0)
    hip_c = O.locatenew("H", Q[0] * N.x + Q[1] * N.y + Q[2] * N.z)
    hip_c.set_vel(N, qd[0] * N.x + qd[1] * N.y + qd[2] * N.z)
    gdir = par["g"] * (sp.sin(par["gamma"]) * N.x - sp.cos(par["gamma"]) * N.z)
    bodies, loads, pts, foot_pts = [], [], {}, {}
    torso_cm = hip_c
    if torso_offset:
        torso_cm = hip_c.locatenew("torso_cm", par["torso_cm_x"] * TB.x + par["torso_cm_z"] * TB.z)
        torso_cm.v2pt_theory(hip_c, N, TB)
    torso = me.RigidBody("torso", torso_cm, TB, par["m_torso"],
                         (me.inertia(TB, par["I_torso_x"], par["I_torso_y"], par["I_torso_z"]),
                          torso_cm))
    bodies.append(torso)
    loads.append((torso_cm, par["m_torso"] * gdir))
    w = [sp.Symbol(name, real=True) for name in INPUT_NAMES + (FOOT_INPUT_NAMES if feet else ())]
    wd = {str(sym): sym for sym in w}
    for side, sign in (("L", 1), ("R", -1)):
        U, Lw = frames[side]
        hip = hip_c.locatenew("hip" + side, sign * par["hip_half_width"] * T2.y)
        hip.v2pt_theory(hip_c, N, T2)
        thigh_cm = hip.locatenew("thigh_cm" + side, par["thigh_cm_z"] * U.z)
        thigh_cm.v2pt_theory(hip, N, U)
        knee = hip.locatenew("knee" + side, -par["thigh_length"] * U.z)
        knee.v2pt_theory(hip, N, U)
        shank_cm = knee.locatenew("shank_cm" + side,
                                  par["shank_cm_x"] * Lw.x + par["shank_cm_z"] * Lw.z)
        shank_cm.v2pt_theory(knee, N, Lw)
        thigh = me.RigidBody("thigh" + side, thigh_cm, U, par["m_thigh"],
                             (me.inertia(U, par["I_thigh_x"], par["I_thigh_y"],
                                         par["I_thigh_z"]), thigh_cm))
        shank = me.RigidBody("shank" + side, shank_cm, Lw, par["m_shank"],
                             (me.inertia(Lw, par["I_shank_x"], par["I_shank_y"],
                                         par["I_shank_z"]), shank_cm))
        bodies += [thigh, shank]
        loads += [(thigh_cm, par["m_thigh"] * gdir), (shank_cm, par["m_shank"] * gdir)]
        F = wd["F" + side + "1"] * N.x + wd["F" + side + "2"] * N.y + wd["F" + side + "3"] * N.z
        Mo = wd["M" + side + "1"] * N.x + wd["M" + side + "2"] * N.y + wd["M" + side + "3"] * N.z
        tk, th = wd["tau_knee_" + side], wd["tau_hip_" + side]
        contact_point, contact_frame = knee, Lw
        if feet:
            Ft = Lw.orientnew("F" + side, "Axis", (Q[10 if side == "L" else 11], Lw.y))
            ankle = knee.locatenew("ankle" + side, par["ankle_x"] * Lw.x + par["ankle_z"] * Lw.z)
            ankle.v2pt_theory(knee, N, Lw)
            foot_cm = ankle.locatenew("foot_cm" + side,
                                      par["foot_cm_x"] * Ft.x + par["foot_cm_z"] * Ft.z)
            foot_cm.v2pt_theory(ankle, N, Ft)
            bodies.append(me.RigidBody("foot" + side, foot_cm, Ft, par["m_foot"],
                                       (me.inertia(Ft, par["I_foot_x"], par["I_foot_y"],
                                                   par["I_foot_z"]), foot_cm)))
            ta = wd["tau_ankle_" + side]
            loads += [(foot_cm, par["m_foot"] * gdir), (Lw, ta * T2.y), (Ft, -ta * T2.y)]
            contact_point, contact_frame = ankle, Ft
            foot_pts[side] = (ankle, Ft)
        loads += [(contact_point, F), (contact_frame, Mo), (U, tk * T2.y), (Lw, -tk * T2.y),
                  (TB, th * T2.y), (U, -th * T2.y)]
        pts[side] = (hip, knee, Lw)

    # generalised speeds of the thesis, for the free coordinates
    omega_T = TB.ang_vel_in(N)
    speed_defs = {1: qd[0], 2: qd[1], 3: qd[2],
                  4: omega_T.dot(T2.x), 5: omega_T.dot(T2.z), 6: omega_T.dot(T2.y),
                  7: qd[6], 8: qd[7], 9: qd[8], 10: qd[9]}
    if feet:
        speed_defs.update({11: qd[10], 12: qd[11]})
    q_ind = [qs[i - 1] for i in free]
    u_ind = [us[i - 1] for i in free]
    kd = [us[i - 1] - speed_defs[i] for i in free]
    kane = me.KanesMethod(N, q_ind=q_ind, u_ind=u_ind, kd_eqs=kd)
    kane.kanes_equations(bodies, loads)
    kdd = kane.kindiffdict()

    qsym = [sp.Symbol(f"q{i}", real=True) for i in free]
    usym = [sp.Symbol(f"u{i}", real=True) for i in free]
    to_sym = {**{qs[i - 1]: s for i, s in zip(free, qsym)},
              **{us[i - 1]: s for i, s in zip(free, usym)}}

    def plain(expr):
        expr = me.msubs(expr, kdd)
        return me.msubs(expr, to_sym)

    qdot = sp.Matrix([plain(kdd[sp.diff(qs[i - 1], t)]) for i in free])
    knee_pos, rot, vknee, omg, hips = {}, {}, {}, {}, {}
    for side, (hip, knee, Lw) in pts.items():
        knee_pos[side] = plain(knee.pos_from(O).to_matrix(N))
        hips[side] = plain(hip.pos_from(O).to_matrix(N))
        rot[side] = plain(N.dcm(Lw))
        vknee[side] = plain(knee.vel(N).to_matrix(N))
        omg[side] = plain(Lw.ang_vel_in(N).to_matrix(N))
    kinetic = plain(sum(b.kinetic_energy(N) for b in bodies))
    potential = plain(-sum(b.mass * gdir.dot(b.masscenter.pos_from(O)) for b in bodies))
    eqs = WalkerEquations(variant, free, qsym, usym, par, w, plain(kane.mass_matrix),
                          plain(kane.forcing), qdot, knee_pos, rot, vknee, omg, hips,
                          kinetic, potential)
    if feet:
        eqs.ankle = {side: plain(a.pos_from(O).to_matrix(N)) for side, (a, _) in foot_pts.items()}
        eqs.foot_rotation = {side: plain(N.dcm(Ft)) for side, (_, Ft) in foot_pts.items()}
        eqs.ankle_velocity = {side: plain(a.vel(N).to_matrix(N))
                              for side, (a, _) in foot_pts.items()}
        eqs.foot_omega = {side: plain(Ft.ang_vel_in(N).to_matrix(N))
                          for side, (_, Ft) in foot_pts.items()}
    if torso_offset:
        eqs.torso_centre = plain(torso_cm.pos_from(O).to_matrix(N))
    return eqs
