"""Conformance checks for hybrid models: are a model's derivatives and monodromy right?

Every model factory of walkerlab passes these checks in the test suite, and users can run
them on their own models:

>>> report = check_kernels(system, x, s, p)          # doctest: +SKIP
>>> report.assert_ok()                                # doctest: +SKIP
>>> check_monodromy(poincare_map, orbit.z).assert_ok()  # doctest: +SKIP

``check_kernels`` compares each derivative kernel the model provides (∂f/∂x, ∂f/∂p,
∂h_i/∂x, ∂h_i/∂p, ∂g_i/∂x, ∂g_i/∂p) with central differences of the kernel it
differentiates. ``check_monodromy`` compares the saltation-based Jacobian of a return map
with central differences of the map itself, and checks that the full monodromy matrix has
the trivial multiplier 1 along the flow.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .analysis.maps import Map
from .errors import WalkerlabError
from .hybrid.system import HybridSystem
from .numerics import FD_REL, central_difference

__all__ = ["ConformanceReport", "check_kernels", "check_monodromy"]


class ConformanceError(WalkerlabError, AssertionError):
    """A model failed a conformance check."""


@dataclass
class ConformanceReport:
    """Relative errors of each check and the tolerance.

    Attributes
    ----------
    errors : dict
        Check name -> relative error (``max|a − b| / max(max|b|, floor)``).
    rtol : float
    skipped : dict
        Check name -> why it does not apply to this map (not counted as a failure).
    """

    errors: dict = field(default_factory=dict)
    rtol: float = 1e-6
    skipped: dict = field(default_factory=dict)

    @property
    def failed(self) -> dict:
        return {k: v for k, v in self.errors.items() if not v <= self.rtol}

    @property
    def ok(self) -> bool:
        return not self.failed

    def assert_ok(self) -> None:
        """Raise ConformanceError listing every failed check."""
        if not self.ok:
            lines = ", ".join(f"{k}: {v:.2e}" for k, v in self.failed.items())
            raise ConformanceError(f"conformance checks failed (rtol {self.rtol:g}): {lines}")


def _rel(a, b, floor=1e-8):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), floor)) if b.size else 0.0


def check_kernels(system: HybridSystem, x, s=None, p=None, *, events=None,
                  rtol: float = 1e-6) -> ConformanceReport:
    """Compare a model's derivative kernels with central differences at one state.

    Parameters
    ----------
    system : HybridSystem
    x : array-like
        A state where the kernels are smooth (not on a switching surface of ``s``).
    s, p : optional
        Discrete state and parameters.
    events : sequence of str, optional
        Events whose gradient and reset Jacobians are checked (default: all). An event whose
        function is ``nan`` at ``(x, s)`` (it cannot occur in that discrete state) is skipped;
        check it at a state of a mode where it is defined.
    rtol : float

    Returns
    -------
    ConformanceReport
        Only kernels the model provides are checked (the others *are* finite differences).
    """
    x = system.state_vector(x)
    s = system.discrete_vector(s) if s is None or isinstance(s, dict) else np.asarray(s)
    p = system.parameter_vector(p)
    rep = ConformanceReport(rtol=rtol)
    if system.jac is not None:
        rep.errors["jac"] = _rel(system.jacobian(x, s, p),
                                 central_difference(lambda v: system.f(v, s, p), x))
    if system.rhs_p is not None:
        rep.errors["rhs_p"] = _rel(system.jacobian_p(x, s, p),
                                   central_difference(lambda q: system.f(x, s, q), p))
    defined = np.isfinite(system.h(x, s, p))
    for name in (events or system.event_names):
        i = system.event_index(name)
        if not defined[i]:
            continue
        if system.event_grad is not None:
            rep.errors[f"event_grad[{name}]"] = _rel(
                system.event_gradient(i, x, s, p),
                central_difference(lambda v: system.h(v, s, p)[i:i + 1], x)[0])
        if system.event_grad_p is not None:
            rep.errors[f"event_grad_p[{name}]"] = _rel(
                system.event_gradient_p(i, x, s, p),
                central_difference(lambda q: system.h(x, s, q)[i:i + 1], p)[0])
        if system.reset_jac is not None:
            rep.errors[f"reset_jac[{name}]"] = _rel(
                system.reset_jacobian(i, x, s, p),
                central_difference(lambda v: system.g(i, v, s, p)[0], x))
        if system.reset_jac_p is not None:
            rep.errors[f"reset_jac_p[{name}]"] = _rel(
                system.reset_jacobian_p(i, x, s, p),
                central_difference(lambda q: system.g(i, x, s, q)[0], p))
    return rep


def _flow_leaves_map(fmap, z, p, extra, fdir) -> bool:
    """Whether the flow along coordinates the map leaves out feeds back into the map's own
    (the phase of a stroboscopic map does; a walker's ignorable position down the slope
    does not), which makes the reduced monodromy's trivial-multiplier check meaningless.

    This needs the monodromy's columns of the coordinates left out: a Poincaré map that
    integrates only its free columns is evaluated again with all of them."""
    full, M = extra.get("flow_direction_full"), extra.get("monodromy")
    free = list(getattr(fmap, "free", ()))
    if full is None or not free:
        return False
    dropped = [i for i in range(full.size) if i not in free]
    if not dropped:
        return False
    if M is None and hasattr(fmap, "with_full_monodromy"):
        M = fmap.with_full_monodromy().evaluate(z, p, jacobian=True).extra["monodromy"]
    if M is None:
        return False
    leak = M[np.ix_(free, dropped)] @ full[dropped]
    return bool(np.linalg.norm(leak) > 1e-9 * max(np.linalg.norm(fdir), 1e-300))


def check_monodromy(fmap: Map, z, p=None, *, params=(), rtol: float = 1e-6,
                    trivial_tol: float = 1e-7, fd_step: float = FD_REL) -> ConformanceReport:
    """Compare the saltation-based Jacobian of a return map with finite differences.

    Parameters
    ----------
    fmap : Map
        Usually a :class:`~walkerlab.PoincareMap`; use tight integrator tolerances
        (``rtol`` ≲ 1e-12) so that the finite differences are accurate.
    z : array-like
        A point (typically a periodic orbit).
    p : optional
    params : sequence of str
        Also compare ∂P/∂p for these parameters.
    rtol : float
    trivial_tol : float
        Allowed distance of the full monodromy's flow multiplier from 1.
    fd_step : float
        Relative step of the central differences (default :data:`~walkerlab.numerics.FD_REL`).
        Their truncation error grows with the map's third derivatives: a map through stiff
        contacts wants a smaller step (with tight integrator tolerances).

    Returns
    -------
    ConformanceReport
        ``monodromy`` (∂P), ``param_jacobian`` (∂P/∂p) and ``trivial_multiplier`` (``|μ − 1|``
        scaled by ``rtol / trivial_tol`` so one tolerance applies). The last is meaningful at
        a periodic orbit only, and is skipped (listed in ``skipped``) when the flow moves
        coordinates that the map leaves out.
    """
    ana = fmap.evaluate(z, p, jacobian=True, params=params)
    fd = fmap.evaluate(z, p, jacobian=True, params=params, method="fd", fd_step=fd_step)
    rep = ConformanceReport(rtol=rtol)
    rep.errors["monodromy"] = _rel(ana.jacobian, fd.jacobian)
    if params:
        rep.errors["param_jacobian"] = _rel(ana.param_jacobian, fd.param_jacobian)
    M = ana.extra.get("reduced_monodromy")
    fdir = ana.extra.get("flow_direction")
    if M is not None and fdir is not None and _flow_leaves_map(fmap, z, p, ana.extra, fdir):
        rep.skipped["trivial_multiplier"] = (
            "the flow moves coordinates the map leaves out (e.g. the phase of a stroboscopic "
            "map), so the reduced monodromy has no trivial multiplier")
    elif M is not None and fdir is not None:
        # the flow direction is an eigenvector of M with eigenvalue 1
        u = fdir / np.linalg.norm(fdir)
        Mu = M @ u
        mu = float(u @ Mu)
        rep.errors["trivial_multiplier"] = (abs(mu - 1.0) + float(np.linalg.norm(Mu - mu * u))) \
            * rtol / trivial_tol
    return rep
