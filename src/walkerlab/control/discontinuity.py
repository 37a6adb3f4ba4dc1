"""Control through a discontinuity: linearised return maps with a control input, feedback
laws, predicted multipliers and gain design (paper 5; thesis secs 2.1.2 and 2.4).

A control parameter ``u`` of a hybrid system moves an event surface (or changes a jump map)
and is changed only once per cycle, on a Poincaré section Σ, while the motion is away from
that discontinuity. From one uncontrolled periodic orbit ``z*`` (at ``u = u*``) the return
map linearises to

    δz_{k+1} = A δz_k + b δu_k + b₀ δu_{k−1},

with ``A = ∂P/∂z`` (saltation matrices at every event) and ``b = ∂P/∂u`` (the event-time
sensitivity ``−h_u / (h_x f⁻)`` times the jump of the vector field, plus ``g_u``, carried to
Σ by the flow) — both from the variational equations of the engine
(:meth:`walkerlab.PoincareMap.evaluate` with ``params``). The second input ``b₀`` is the trap
of the control probe: it is zero when Σ does not move with ``u`` and ``u`` is switched on Σ
and held to the next crossing, but when Σ is itself the controlled event surface (an impact
map, with ``u`` switched after the impact) the state on Σ depends on the *previous* value
``u_{k−1}``, a hidden state, and ``b₀ = ∂P/∂x_Σ · ∂x_Σ/∂u_{k−1}``.

A feedback law ``δu_k = kᵀ δz_k + κ δu_{k−1}`` (:class:`FeedbackLaw`; ``κ = 0`` held, ``κ = 1``
incremental ``u_k = u_{k−1} + kᵀ δz_k``) gives the closed loop on ``(δz, δu_{k−1})``

    J = [[A + b kᵀ, b₀ + κ b], [kᵀ, κ]],

which reduces to the thesis' ``A + b kᵀ`` (eq. 2.81) when ``b₀ = 0`` and ``κ = 0``. Its
eigenvalues are the predicted multipliers of the controlled orbit: no simulation of the
controlled system is needed. :mod:`walkerlab.control.simulation` simulates the controlled
system to measure them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import schur
from scipy.optimize import linear_sum_assignment, minimize_scalar

from ..analysis.orbits import PeriodicOrbit, multipliers_of
from ..analysis.poincare import PoincareMap
from ..errors import ConvergenceError, ModelError
from .inputs import ControlInput, ParameterInput

__all__ = ["ControlledMap", "ControlLinearisation", "FeedbackLaw", "place_multipliers",
           "root_locus", "minimise_spectral_radius", "multiplier_distance"]


@dataclass(frozen=True)
class FeedbackLaw:
    """The once-per-cycle law ``u_k = u* + clip(kᵀ (z_k − z*) + κ (u_{k−1} − u*))``.

    Attributes
    ----------
    gain : ndarray
        ``k``, one entry per map coordinate (units of the control per unit of coordinate).
    z_ref : ndarray
        The orbit ``z*`` the law holds the motion on (its point on Σ).
    u_ref : float
        The nominal control ``u*`` on that orbit.
    kappa : float
        Gain on the previous control deviation: 0 for a held law, 1 for the incremental law
        ``u_k = u_{k−1} + kᵀ δz_k``, anything else for a design on the augmented state.
    limit : float
        Largest allowed ``|u_k − u*|`` (the actuator's range); the linear analysis assumes it
        is not reached. Default: unlimited.
    """

    gain: np.ndarray
    z_ref: np.ndarray
    u_ref: float
    kappa: float = 0.0
    limit: float = np.inf

    def __post_init__(self):
        object.__setattr__(self, "gain", np.array(self.gain, dtype=float).ravel())
        object.__setattr__(self, "z_ref", np.array(self.z_ref, dtype=float).ravel())
        if self.gain.size != self.z_ref.size:
            raise ModelError(f"the gain has {self.gain.size} entries but the reference point "
                             f"has {self.z_ref.size}")
        if not np.all(np.isfinite(self.gain)) or not np.isfinite(self.kappa):
            raise ModelError(f"feedback gains must be finite, got k={self.gain}, "
                             f"kappa={self.kappa}")
        if not self.limit > 0:
            raise ModelError(f"the control limit must be positive, got {self.limit}")

    def scaled(self, factor: float) -> "FeedbackLaw":
        """The same law with ``k`` multiplied by ``factor`` (a point of a root locus)."""
        return FeedbackLaw(self.gain * factor, self.z_ref, self.u_ref, self.kappa, self.limit)

    def control(self, z, u_prev: float) -> float:
        """The control ``u_k`` for the state ``z`` on Σ and the previous control value."""
        du = (float(self.gain @ (np.asarray(z, dtype=float) - self.z_ref))
              + self.kappa * (u_prev - self.u_ref))
        return self.u_ref + float(np.clip(du, -self.limit, self.limit))


@dataclass(frozen=True)
class ControlLinearisation:
    """``δz_{k+1} = A δz_k + b δu_k + b₀ δu_{k−1}`` about a periodic orbit.

    Attributes
    ----------
    A : ndarray (n, n)
        Jacobian of the return map (the uncontrolled orbit's monodromy on Σ).
    b : ndarray (n,)
        Response to the control switched on Σ and held to the next crossing.
    b_prev : ndarray (n,)
        Response to the previous control value (zero unless Σ moves with the control).
    z : ndarray
        The orbit's point on Σ.
    u : float
        The nominal control value ``u*``.
    parameter : str
        Name of the control (the parameter, or the :class:`ControlInput`'s name).
    coordinate_names : tuple of str
    """

    A: np.ndarray
    b: np.ndarray
    b_prev: np.ndarray
    z: np.ndarray
    u: float
    parameter: str
    coordinate_names: tuple

    @property
    def hidden_state(self) -> bool:
        """Whether the previous control value acts (``b₀ ≠ 0``): the map then needs the
        augmented state ``(δz, δu_{k−1})``."""
        return bool(np.any(self.b_prev))

    @property
    def open_loop_multipliers(self) -> np.ndarray:
        """Eigenvalues of ``A`` by decreasing modulus."""
        return multipliers_of(self.A)[0]

    def closed_loop(self, law: FeedbackLaw) -> np.ndarray:
        """The closed-loop Jacobian: ``A + b kᵀ`` when ``b₀ = 0`` and ``κ = 0``, otherwise
        ``[[A + b kᵀ, b₀ + κ b], [kᵀ, κ]]`` on ``(δz, δu_{k−1})``."""
        k = self._gain(law)
        top = self.A + np.outer(self.b, k)
        if not self.hidden_state and law.kappa == 0.0:
            return top
        n = self.A.shape[0]
        J = np.zeros((n + 1, n + 1))
        J[:n, :n] = top
        J[:n, n] = self.b_prev + law.kappa * self.b
        J[n, :n] = k
        J[n, n] = law.kappa
        return J

    def multipliers(self, law: FeedbackLaw) -> np.ndarray:
        """Predicted multipliers of the controlled orbit (eigenvalues of :meth:`closed_loop`)."""
        return multipliers_of(self.closed_loop(law))[0]

    def conditioning(self, law: FeedbackLaw) -> tuple[np.ndarray, np.ndarray]:
        """Predicted multipliers (by decreasing modulus) and their eigenvalue condition
        numbers ``‖wᵢ‖‖vᵢ‖/|wᵢᴴvᵢ|`` (left and right eigenvectors): how much an error in
        the return map's Jacobian moves each one. Large values (1e4 and up) come with nearly
        repeated placed multipliers of a single-input design and make the design fragile."""
        J = self.closed_loop(law)
        mu, V = np.linalg.eig(J)
        W = np.linalg.inv(V)             # rows: left eigenvectors with W V = I
        kappa = np.linalg.norm(W, axis=1) * np.linalg.norm(V, axis=0)
        order = np.argsort(-np.abs(mu), kind="stable")
        return mu[order], kappa[order]

    def naive_multipliers(self, law: FeedbackLaw) -> np.ndarray:
        """Eigenvalues of ``A + b kᵀ`` alone: the prediction that ignores ``b₀`` and ``κ``
        (wrong when :attr:`hidden_state`; shown in the chapter as the trap)."""
        return multipliers_of(self.A + np.outer(self.b, self._gain(law)))[0]

    def augmented(self) -> tuple[np.ndarray, np.ndarray]:
        """The pair ``(A₃, B₃) = ([[A, b₀], [0, 0]], [b; 1])`` on ``(δz, δu_{k−1})``: a
        state-feedback gain ``[kᵀ, κ]`` on it is the law ``(k, κ)``."""
        n = self.A.shape[0]
        A3 = np.zeros((n + 1, n + 1))
        A3[:n, :n] = self.A
        A3[:n, n] = self.b_prev
        return A3, np.append(self.b, 1.0)

    def law(self, gain, *, kappa: float = 0.0, limit: float = np.inf) -> FeedbackLaw:
        """A feedback law about this orbit with the given gain."""
        return FeedbackLaw(gain, self.z, self.u, kappa, limit)

    def _gain(self, law: FeedbackLaw) -> np.ndarray:
        if law.gain.size != self.A.shape[0]:
            raise ModelError(f"the gain has {law.gain.size} entries; the map has "
                             f"{self.A.shape[0]} coordinates ({', '.join(self.coordinate_names)})")
        return law.gain


def _poincare_map_on(pmap: PoincareMap, free) -> PoincareMap:
    """The same Poincaré map with other free coordinates (shifts kept where they apply)."""
    names = [pmap.system.states[i] for i in free]
    shift = {pmap.system.states[i]: v for i, v in zip(pmap.free, pmap.shift)
             if v and pmap.system.states[i] in names}
    return PoincareMap(pmap.system, pmap.section, period=pmap.period, s0=pmap.s0,
                       arrival=pmap.arrival, transform=pmap.transform, free=names,
                       reference=pmap.reference, shift=shift,
                       p=dict(zip(pmap.parameter_names, pmap.default_parameters())),
                       t_max=pmap.t_max, min_return_time=pmap.min_return_time,
                       integrator=pmap.integrator, full_monodromy=pmap.full_monodromy)


class ControlledMap:
    """A Poincaré map with a control parameter changed once per return.

    Parameters
    ----------
    pmap : PoincareMap
        The uncontrolled return map; its parameters give the nominal control ``u*``.
    control : str or ControlInput
        The control: a parameter name (the control is that parameter), or a
        :class:`~walkerlab.control.ControlInput` that sets several parameters from one
        scalar (a foot turned about its ankle). It should act only on an event surface or
        a jump map, away from Σ, for the control to act "through the discontinuity"; the
        linearisation is right for any parameter.
    section_coordinate : str, optional
        Only when Σ is itself an event surface that moves with the control: a state that is
        not a map coordinate and that the section fixes, ``h_Σ(x, u) = 0`` (e.g. the hammer
        position ``x = σ`` on an impact section). The map's start state then depends on the
        previous control value (solved from ``h_Σ(x, u_{k−1}) = 0``); the control is switched
        after the crossing and acts from the next crossing on.

    Raises
    ------
    ModelError
        ``section_coordinate`` given for a section that does not depend on the control, or
        that is one of the map's coordinates; or a section that depends on the control
        without ``section_coordinate``.
    """

    def __init__(self, pmap: PoincareMap, control: str | ControlInput, *,
                 section_coordinate: str | None = None):
        self.pmap = pmap
        self.system = pmap.system
        self.control = ParameterInput(control) if isinstance(control, str) else control
        if not isinstance(self.control, ControlInput):
            raise ModelError(f"the control must be a parameter name or a ControlInput, got "
                             f"{control!r}")
        self.parameter = self.control.name
        self.parameter_idx = np.array([pmap.parameter_index(n)
                                       for n in self.control.parameters], dtype=np.int64)
        self._base = pmap.default_parameters()[self.parameter_idx]
        self.u_nominal = float(self.control.nominal(self._base))
        self.dim = pmap.dim
        self.coordinate_names = pmap.coordinate_names
        self.shift = pmap.shift.copy()
        sec = pmap.section_index
        hp = self.system.event_gradient_p(sec, pmap.reference, pmap.discrete_state(
            pmap.reference, pmap.default_parameters()), pmap.default_parameters())
        moves = bool(hp[self.parameter_idx] @ self.control.derivative(self.u_nominal,
                                                                      self._base) != 0.0)
        if section_coordinate is None:
            if moves:
                raise ModelError(f"the section {pmap.section!r} moves with {self.parameter!r}: "
                                 "give section_coordinate (the state the section fixes), or use "
                                 "a section that does not depend on the control")
            self.dep = None
            self._map = pmap
        else:
            if not moves:
                raise ModelError(f"the section {pmap.section!r} does not depend on "
                                 f"{self.parameter!r}; leave section_coordinate out")
            dep = self.system.state_index(section_coordinate)
            if dep in pmap.free:
                raise ModelError(f"{section_coordinate!r} is a map coordinate; the section "
                                 "coordinate must be one of the states the map holds fixed")
            self.dep = dep
            self._map = _poincare_map_on(pmap, np.append(pmap.free, dep))

    def lift(self, z, u_prev: float | None = None) -> np.ndarray:
        """Map coordinates of the start of a return (plus the section coordinate, solved
        from ``h_Σ(x, u_prev) = 0`` by Newton's method, when Σ moves with the control)."""
        z = np.asarray(z, dtype=float)
        if self.dep is None:
            return z
        p = self.parameters(self.u_nominal if u_prev is None else u_prev)
        x = self.pmap.full_state(z)
        sec = self.pmap.section_index
        s = self.pmap.discrete_state(x, p)
        for _ in range(30):
            h = self.system.h(x, s, p)[sec]
            dh = self.system.event_gradient(sec, x, s, p)[self.dep]
            if dh == 0.0:
                raise ModelError(f"the section {self.pmap.section!r} does not depend on "
                                 f"{self.system.states[self.dep]!r} at {x}")
            x[self.dep] -= h / dh
            if abs(h) <= 1e-14 * max(1.0, abs(x[self.dep])):
                return np.append(z, x[self.dep])
        raise ConvergenceError(f"no point of the section {self.pmap.section!r} found along "
                               f"{self.system.states[self.dep]!r} from {x} (last |h| = "
                               f"{abs(h):.2e}); start nearer the section")

    def parameters(self, u: float) -> np.ndarray:
        """The full parameter vector with the control at ``u``."""
        p = self.pmap.default_parameters()
        p[self.parameter_idx] = self.control.values(u, self._base)
        return p

    def step(self, z, u: float, u_prev: float | None = None, *, full: bool = False):
        """One return of the hybrid system with the control held at ``u`` from Σ on.

        Parameters
        ----------
        z : array-like
            Map coordinates on Σ.
        u : float
            Control value for this return.
        u_prev : float, optional
            Control value of the previous return (matters only when Σ moves with the
            control; default the nominal value).
        full : bool
            Also return the :class:`~walkerlab.analysis.maps.MapEvaluation` (with the
            trajectory and the return time).

        Returns
        -------
        ndarray, or (ndarray, MapEvaluation) when ``full``
            The map coordinates at the next crossing, less the map's ``shift`` (an unwrapped
            phase is brought back), so that a periodic orbit is a fixed point.
        """
        ev = self._map.evaluate(self.lift(z, u_prev), self.parameters(u))
        image = ev.image[:self.dim] - self.shift
        return (image, ev) if full else image

    def linearise(self, orbit: PeriodicOrbit | np.ndarray) -> ControlLinearisation:
        """``A``, ``b`` and ``b₀`` at a periodic orbit of the uncontrolled map, from the
        variational equations with saltation (no simulation of the controlled system).

        Parameters
        ----------
        orbit : PeriodicOrbit or array-like
            The orbit (at the nominal control), or its point on Σ.
        """
        z = np.asarray(orbit.z if isinstance(orbit, PeriodicOrbit) else orbit, dtype=float)
        w = self.lift(z)
        ev = self._map.evaluate(w, self.parameters(self.u_nominal), jacobian=True,
                                params=self.control.parameters)
        n = self.dim
        dp = self.control.derivative(self.u_nominal, self._base)
        A = ev.jacobian[:n, :n]
        b = ev.param_jacobian[:n, :] @ dp
        if self.dep is None:
            b_prev = np.zeros(self.dim)
        else:
            # the start state stays on the section: x_dep(z, u_prev) from h_Σ = 0
            p = self.parameters(self.u_nominal)
            x = self.pmap.full_state(z)
            x[self.dep] = w[-1]
            s = self.pmap.discrete_state(x, p)
            sec = self.pmap.section_index
            hx = self.system.event_gradient(sec, x, s, p)
            hu = self.system.event_gradient_p(sec, x, s, p)[self.parameter_idx] @ dp
            column = ev.jacobian[:n, n]
            A = A - np.outer(column, hx[self.pmap.free]) / hx[self.dep]
            b_prev = -column * hu / hx[self.dep]
        return ControlLinearisation(A, b, b_prev, z.copy(), self.u_nominal, self.parameter,
                                    self.coordinate_names)


# ---- gain design -----------------------------------------------------------------------

def _controllable_basis(A, b, tol):
    n = A.shape[0]
    cols = [b]
    for _ in range(n - 1):
        cols.append(A @ cols[-1])
    U, sv, _ = np.linalg.svd(np.column_stack(cols))
    rank = int(np.sum(sv > tol * max(sv[0], 1e-300)))
    return U[:, :rank]


def _ackermann(A, b, targets):
    """Gain k with eig(A + b kᵀ) = targets for a controllable single-input pair."""
    n = A.shape[0]
    C = np.column_stack([np.linalg.matrix_power(A, j) @ b for j in range(n)])
    coeffs = np.real_if_close(np.poly(targets), tol=1e6)
    if np.iscomplexobj(coeffs):
        raise ModelError(f"complex target multipliers must come in conjugate pairs: {targets}")
    phi = sum(c * np.linalg.matrix_power(A, n - j) for j, c in enumerate(coeffs))
    last = np.linalg.solve(C.T, np.eye(n)[-1])
    return -(last @ phi)


def place_multipliers(lin: ControlLinearisation, targets, *, law: str = "held",
                      which: str = "all", limit: float = np.inf,
                      tol: float = 1e-9) -> FeedbackLaw:
    """A feedback law that places the controlled multipliers (pole placement).

    With ``which="all"`` every controllable multiplier is placed; the uncontrollable ones
    (e.g. the zero multipliers of a map whose image lies on a lower-dimensional set) stay
    where they are and are not counted in ``targets``. With ``which="largest"`` only the
    ``len(targets)`` multipliers of largest modulus are moved and every other one stays
    exactly where it is: the gain lies in their left invariant subspace ``W`` (``k = W c``),
    so ``Wᵀ(A + b kᵀ) = (Λ + Wᵀb cᵀ) Wᵀ`` and the complementary right invariant subspace
    is untouched. This is the design for a high-dimensional map with a few unstable
    multipliers (a walker's stride map), where placing all of them needs huge gains.

    Parameters
    ----------
    lin : ControlLinearisation
    targets : sequence of complex
        Desired multipliers (complex ones in conjugate pairs). With ``which="all"``, as many
        as the controllable dimension: of ``(A, b)`` for a held law without hidden state; of
        the augmented pair (:meth:`ControlLinearisation.augmented`) when the previous control
        acts. With ``which="largest"``, any number ``r`` (the ``r`` largest are moved). Keep
        them distinct and apart from the multipliers left in place: nearly repeated
        closed-loop multipliers of a single-input design are ill-conditioned.
    law : {"held", "incremental"}
        ``"held"``: ``δu_k = kᵀ δz_k`` (plus ``κ δu_{k−1}`` designed on the augmented state
        when :attr:`~ControlLinearisation.hidden_state`). ``"incremental"``:
        ``u_k = u_{k−1} + kᵀ δz_k``, for a control that acts only through its change
        (``b₀ = −b``); the closed loop then has the targets and a neutral multiplier 1 (the
        offset of the control drifts without changing the motion's stability).
    which : {"all", "largest"}
        Place every controllable multiplier, or move only the ``len(targets)`` largest.
    limit : float
        Actuator range given to the law.
    tol : float
        Relative singular-value threshold of the controllability test.

    Raises
    ------
    ModelError
        Wrong number of targets (the message gives the controllable dimension and the
        multipliers that cannot be moved), an incremental law where ``b₀ ≠ −b``, an
        unknown ``law`` or ``which``; with ``which="largest"``, a split of equal-modulus
        multipliers (a complex pair) or leading multipliers the control cannot move.
    """
    targets = np.atleast_1d(np.asarray(targets, dtype=complex))
    if law == "held":
        A, b = lin.augmented() if lin.hidden_state else (lin.A, lin.b)
    elif law == "incremental":
        if np.max(np.abs(lin.b_prev + lin.b)) > 1e-6 * max(np.max(np.abs(lin.b)), 1e-300):
            raise ModelError("an incremental law is designed here only when the control acts "
                             "through its change (b_prev = -b); use law='held', which designs "
                             "on the augmented state")
        A, b = lin.A, lin.b
    else:
        raise ModelError(f"law must be 'held' or 'incremental', got {law!r}")
    if which == "largest":
        k = _place_leading(A, b, targets, tol)
    elif which == "all":
        k = _place_all(A, b, targets, tol)
    else:
        raise ModelError(f"which must be 'all' or 'largest', got {which!r}")
    if law == "incremental":
        return lin.law(k, kappa=1.0, limit=limit)
    if lin.hidden_state:
        return lin.law(k[:-1], kappa=float(k[-1]), limit=limit)
    return lin.law(k, limit=limit)


def _place_all(A, b, targets, tol):
    Q = _controllable_basis(A, b, tol)
    r = Q.shape[1]
    if targets.size != r:
        P = np.linalg.svd(Q, full_matrices=True)[0][:, r:]
        fixed = multipliers_of(P.T @ A @ P)[0] if P.size else np.zeros(0)
        raise ModelError(f"{targets.size} target multipliers given, but the control can move "
                         f"{r} of the {A.shape[0]} (the others stay at "
                         f"{_readable(fixed)}); give {r} targets")
    return Q @ _ackermann(Q.T @ A @ Q, Q.T @ b, targets)


def _readable(values) -> list:
    """Multipliers for an error message, to 6 decimals: the real ones as real numbers."""
    return [float(v.real) if v.imag == 0 else complex(v)
            for v in np.round(np.asarray(values, dtype=complex), 6)]


def _place_leading(A, b, targets, tol):
    """Gain moving the ``len(targets)`` largest-modulus eigenvalues of ``A`` to ``targets``
    and leaving the others in place (see :func:`place_multipliers`)."""
    r = targets.size
    n = A.shape[0]
    if not 0 < r <= n:
        raise ModelError(f"give between 1 and {n} target multipliers, got {r}")
    moduli = np.sort(np.abs(np.linalg.eigvals(A)))[::-1]
    if r < n and moduli[r - 1] - moduli[r] <= 1e-9 * max(moduli[0], 1e-300):
        other = f"{r + 1} or {r - 1}" if r > 1 else f"{r + 1}"
        raise ModelError(f"the {r} largest multipliers cannot be separated from the next one "
                         f"(moduli {np.round(moduli[:r + 1], 9).tolist()}): multipliers of equal "
                         f"modulus (a complex pair, or a pair +-lambda) are moved together, so "
                         f"give {other} targets")
    threshold = 0.5 * (moduli[r - 1] + moduli[r]) if r < n else -1.0
    T, Z, sdim = schur(A.T, output="real", sort=lambda re, im: np.hypot(re, im) > threshold)
    if sdim != r:
        raise ModelError(f"could not isolate the {r} largest multipliers (got {sdim})")
    W = Z[:, :r]
    lam, beta = T[:r, :r].T, W.T @ b
    if _controllable_basis(lam, beta, tol).shape[1] < r:
        raise ModelError(f"the control cannot move the leading multipliers "
                         f"{_readable(np.linalg.eigvals(lam))}: the input has no "
                         "component along their left eigenvectors; use another control")
    return W @ _ackermann(lam, beta, targets)


def root_locus(lin: ControlLinearisation, law: FeedbackLaw, scales) -> np.ndarray:
    """Predicted multipliers along the ray ``k = s·k̂`` of gains (``κ`` fixed).

    Parameters
    ----------
    lin : ControlLinearisation
    law : FeedbackLaw
        Gives the direction ``k̂`` (its gain) and ``κ``.
    scales : array-like
        The scalar gains ``s``.

    Returns
    -------
    ndarray (len(scales), dim)
        Multipliers by decreasing modulus at each scale.
    """
    return np.array([lin.multipliers(law.scaled(s)) for s in np.asarray(scales, dtype=float)])


def minimise_spectral_radius(lin: ControlLinearisation, law: FeedbackLaw,
                             bounds: tuple[float, float], *,
                             grid: int = 401) -> tuple[float, float]:
    """The scale ``s`` of ``k = s·k̂`` in ``bounds`` that minimises the spectral radius of the
    closed loop, and that radius.

    The radius is a continuous but non-smooth function of ``s`` (it has corners where two
    multipliers exchange the lead), so a grid locates the basin of the minimum and a bounded
    scalar search refines it inside the neighbouring grid cells.
    """
    lo, hi = map(float, bounds)
    if not hi > lo:
        raise ModelError(f"bounds must be increasing, got {bounds}")

    def radius(s):
        return float(np.max(np.abs(lin.multipliers(law.scaled(s)))))
    s_grid = np.linspace(lo, hi, grid)
    values = np.array([radius(s) for s in s_grid])
    j = int(np.argmin(values))
    a, c = s_grid[max(j - 1, 0)], s_grid[min(j + 1, grid - 1)]
    res = minimize_scalar(radius, bounds=(a, c), method="bounded",
                          options={"xatol": 1e-12 * max(1.0, abs(s_grid[j]))})
    if res.fun <= values[j]:
        return float(res.x), float(res.fun)
    return float(s_grid[j]), float(values[j])


def multiplier_distance(a, b) -> float:
    """Largest distance between paired multipliers of two sets (the worst disagreement of a
    prediction with a measurement); the pairing is the one-to-one assignment with the least
    total distance."""
    a = np.atleast_1d(np.asarray(a, dtype=complex))
    b = np.atleast_1d(np.asarray(b, dtype=complex))
    if a.size != b.size:
        raise ModelError(f"cannot pair {a.size} multipliers with {b.size}")
    cost = np.abs(a[:, None] - b[None, :])
    rows, cols = linear_sum_assignment(cost)
    return float(np.max(cost[rows, cols])) if a.size else 0.0
