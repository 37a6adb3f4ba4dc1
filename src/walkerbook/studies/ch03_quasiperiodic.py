"""Papers 3 and 4 (grazing of a quasiperiodic attractor): the computations behind the chapter.

:func:`grazing_setup` builds, in a few seconds, everything the chapter derives from the
wall-free flow of the forced van der Pol oscillator
(:func:`walkerlab.models.van_der_pol_impact`): the invariant curve on two stroboscopic
sections, its rotation number, the grazing point, the discontinuity mapping and the
paper-4 circle map. The sweeps past grazing (:func:`post_grazing_scan`,
:func:`predicted_scan`) take minutes and are stored with :func:`walkerbook.cache.cached`
(:func:`run`). Recompute them with::

    .venv/bin/python -m walkerbook.studies.ch03_quasiperiodic          # writes data/cache/paper3-*.json

Sections: ``θ_g`` is the forcing phase of the grazing point; the attractor is recorded on
the section ``θ_m = θ_g − π`` half a period before it, so that every impact happens in the
middle of an iterate. Both curves are labelled with the same rotation coordinate ``ψ``
(sample ``k`` of the orbit at ``ψ = kρ``); the half-period flow from ``θ_m`` to ``θ_g``
maps ``ψ`` to itself.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from walkerlab.analysis.grazing import (CorrectedMap, GrazingCircleMap, GrazingPoint,
                                        ImpactDiscontinuityMapping, locate_grazing)
from walkerlab.analysis.invariant_curves import (InvariantCurve, RotationCurve,
                                                 fit_invariant_curve, fit_rotation_curve,
                                                 rotation_number, stroboscopic_samples)
from walkerlab.analysis.lyapunov import lyapunov_spectrum, lyapunov_spectrum_map
from walkerlab.errors import ModelError
from walkerlab.hybrid.integrate import integrate
from walkerlab.hybrid.system import HybridSystem
from walkerlab.models.impact_oscillator import van_der_pol_impact
from . import code_digest, run_study, study_main

__all__ = ["GrazingSetup", "grazing_setup", "one_iterate_jumps", "post_grazing_attractor",
           "post_grazing_scan", "predicted_scan", "DELTAS", "STUDIES", "run"]

#: wall position far from the attractor: the impact-free flow
FREE_SIGMA = 10.0
#: integrator options of every run of this chapter
INTEGRATOR = dict(method="dop853", rtol=1e-10, atol=1e-12)
#: distances past grazing of the sweeps
DELTAS = (1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2)


@dataclass(frozen=True)
class GrazingSetup:
    """The wall-free attractor and the objects derived from it (see the module docstring).

    Attributes
    ----------
    system : HybridSystem
    parameters : dict
        ``eps, A, omega, r``.
    period : float
        Forcing period ``2π/ω``.
    grazing : GrazingPoint
        ``grazing.value`` is the grazing wall position ``σ_g``.
    theta_m : float
        Phase of the recording section (``θ_g − π``).
    section : ndarray, shape (N, 3)
        Wall-free orbit on the section ``θ_m``.
    at_grazing_phase : ndarray, shape (N, 3)
        The same orbit half a period later, on the section ``θ_g``.
    rho : float
        Rotation number (clockwise turns per forcing period, weighted Birkhoff average).
    curve : InvariantCurve
        Radial Fourier fit of the curve on ``θ_m`` (for normal distances).
    rotation_curve : RotationCurve
        The curve on ``θ_m`` against ``ψ`` (phases of attractor points).
    grazing_curve : RotationCurve
        The curve on ``θ_g`` against ``ψ`` (the circle map's coefficients).
    circle_map : GrazingCircleMap
    """

    system: HybridSystem
    parameters: dict
    period: float
    grazing: GrazingPoint
    theta_m: float
    section: np.ndarray
    at_grazing_phase: np.ndarray
    rho: float
    curve: InvariantCurve
    rotation_curve: RotationCurve
    grazing_curve: RotationCurve
    circle_map: GrazingCircleMap

    @property
    def sigma_g(self) -> float:
        """The grazing wall position."""
        return self.grazing.value

    def wall(self, delta: float) -> dict:
        """Parameters with the wall a distance ``delta`` past grazing."""
        return dict(self.parameters, sigma=self.sigma_g - delta)

    @property
    def free(self) -> dict:
        """Parameters of the wall-free flow."""
        return dict(self.parameters, sigma=FREE_SIGMA)

    def dmap(self, delta: float, order: str = "linear") -> ImpactDiscontinuityMapping:
        """The discontinuity mapping at the grazing point with the wall ``delta`` past it."""
        return ImpactDiscontinuityMapping(self.system, "impact", self.grazing.state,
                                          p=self.wall(delta), order=order)

    def corrected_map(self, delta: float, order: str = "linear") -> CorrectedMap:
        """The predicted stroboscopic map on ``θ_m`` (wall-free flow + ZDM at ``θ_g``)."""
        return CorrectedMap(self.system, self.dmap(delta, order), period=self.period,
                            lead=self.period / 2, free=["x", "v"],
                            reference={"theta": self.theta_m}, p=self.free,
                            integrator=INTEGRATOR)


def grazing_setup(eps: float = 0.2, A: float = 0.3, omega: float = 1.618, r: float = 0.8,
                  count: int = 20000, transient: int = 1000,
                  harmonics: int = 40) -> GrazingSetup:
    """The wall-free attractor, its grazing point and the derived maps (a few seconds).

    Parameters
    ----------
    eps, A, omega, r : float
        Model parameters (:func:`~walkerlab.models.van_der_pol_impact`).
    count : int
        Section points of the wall-free orbit.
    transient : int
        Forcing periods discarded first.
    harmonics : int
        Fourier harmonics of the curve fits.
    """
    params = dict(eps=eps, A=A, omega=omega, r=r)
    system = van_der_pol_impact(**params, sigma=FREE_SIGMA)
    free = dict(params, sigma=FREE_SIGMA)
    T = 2.0 * np.pi / omega
    _, traj = stroboscopic_samples(system, [2.0, 0.0, 0.0], T, count, p=free,
                                   transient=transient, integrator=INTEGRATOR)
    apex = traj.events.x_before[traj.events.of("apex")]
    grazing = locate_grazing(apex, coordinate=0, phase=2)
    theta_m = float(np.mod(grazing.phase - np.pi, 2.0 * np.pi))
    x_m = integrate(system, traj.x, np.mod(theta_m - traj.x[2], 2 * np.pi) / omega or T,
                    p=free, save_steps=False, **INTEGRATOR).x
    times = T * np.arange(count)[:, None] + np.array([0.0, T / 2])
    times = times.ravel()[1:]
    tr = integrate(system, x_m, (0.0, T * count), p=free, t_eval=times, save_steps=False,
                   max_events=10 * count, **INTEGRATOR)
    both = np.vstack([x_m, tr.x_eval])
    both[:, 2] = np.mod(both[:, 2], 2.0 * np.pi)
    section, at_g = both[0::2], both[1::2]
    curve = fit_invariant_curve(section[:, :2], harmonics=harmonics)
    rho = rotation_number(section[:, :2], curve.center, clockwise=True)
    rot_m = fit_rotation_curve(section, rho, harmonics=harmonics)
    rot_g = fit_rotation_curve(at_g, rho, harmonics=harmonics)
    dmap = ImpactDiscontinuityMapping(system, "impact", grazing.state,
                                      p=dict(params, sigma=grazing.value))
    circle = GrazingCircleMap.from_flow(rot_g, dmap)
    return GrazingSetup(system, params, T, grazing, theta_m, section, at_g, rho, curve, rot_m,
                        rot_g, circle)


def one_iterate_jumps(setup: GrazingSetup, delta: float, *, order: str = "linear",
                      most: int = 400) -> dict:
    """One period from points of the wall-free curve, with the wall and as predicted.

    The points of the curve on ``θ_m`` whose pass near the grazing point impacts
    (``h_min < 0`` on ``θ_g``) are mapped one period with the wall (direct simulation), by
    the corrected map ``P₀ ∘ D`` and by the wall-free flow.

    Raises
    ------
    ModelError
        If no point of the curve impacts (``delta`` too small for the number of points).

    Returns
    -------
    dict
        ``fraction`` of curve points that impact; for those (at most ``most``, evenly
        spread): the maximum impact speed simulated and predicted; the jump from the
        wall-free image, its largest size, its tangential (phase, turns) and normal parts,
        simulated and predicted; the error of the prediction (median and max).
    """
    dmap = setup.dmap(delta, order)
    hmin = np.array([dmap.h_min(y) for y in setup.at_grazing_phase[:-1]])
    idx = np.flatnonzero(hmin < 0)
    if not idx.size:
        raise ModelError(f"no point of the {hmin.size}-point wall-free curve impacts at "
                         f"delta={delta:g}; raise delta or the setup's count")
    fraction = idx.size / hmin.size
    if idx.size > most:
        idx = idx[np.linspace(0, idx.size - 1, most).astype(int)]
    cmap = setup.corrected_map(delta, order)
    sim, pred, speed_sim, speed_pred = [], [], [], []
    for k in idx:
        tr = integrate(setup.system, setup.section[k], setup.period, p=setup.wall(delta),
                       save_steps=False, **INTEGRATOR)
        hits = tr.events.of("impact")
        speed_sim.append(float(tr.events.x_before[hits[0], 1]) if hits.size else 0.0)
        ev = cmap.evaluate(setup.section[k, :2])
        speed_pred.append(ev.extra["impact_speed"])
        sim.append(tr.x[:2])
        pred.append(ev.image)
    sim, pred = np.array(sim), np.array(pred)
    base = setup.section[idx + 1, :2]
    rc = setup.rotation_curve

    def phase_jump(pts):
        return np.mod(rc.phase_of(pts) - rc.phase_of(base) + 0.5, 1.0) - 0.5

    err = np.linalg.norm(sim - pred, axis=1)
    return dict(delta=delta, fraction=fraction, points=int(idx.size),
                speed_sim=max(speed_sim), speed_pred=max(speed_pred),
                jump_sim=float(np.linalg.norm(sim - base, axis=1).max()),
                jump_pred=float(np.linalg.norm(pred - base, axis=1).max()),
                phase_sim=float(np.abs(phase_jump(sim)).max()),
                phase_pred=float(np.abs(phase_jump(pred)).max()),
                normal_sim=float(np.abs(setup.curve.normal_distance(sim)).max()),
                normal_pred=float(np.abs(setup.curve.normal_distance(pred)).max()),
                error_median=float(np.median(err)), error_max=float(err.max()))


def _phase_statistics(setup, points):
    psi = setup.rotation_curve.phase_of(points)
    steps = np.mod(np.diff(psi), 1.0)
    normal = setup.curve.normal_distance(points)
    return psi, float(np.mean(steps)), normal


def post_grazing_attractor(delta: float, *, transient: int = 3000, count: int = 20000,
                           lyapunov_periods: int = 20000, keep: int = 400,
                           setup: GrazingSetup | None = None) -> dict:
    """Direct simulation with the wall ``delta`` past grazing, recorded on ``θ_m``.

    Returns
    -------
    dict
        ``rho`` (mean advance of ``ψ`` per period), ``d_max`` and ``d_mean`` (largest and
        mean absolute normal distance from the wall-free curve), ``impacts_per_period``,
        ``max_impact_speed``, the Lyapunov exponents per period of the flow (saltation at
        impacts; the zero exponent of the forcing phase dropped; ``None`` when
        ``lyapunov_periods`` is 0) with ``lyapunov_spread`` (largest range of the running
        estimates over the last quarter of the run, a rough error bar), and the last
        ``keep`` section points with their phases.
    """
    setup = setup or grazing_setup()
    start = setup.section[0]
    pts, tr = stroboscopic_samples(setup.system, start, setup.period, count,
                                   p=setup.wall(delta), transient=transient,
                                   integrator=INTEGRATOR)
    z = pts[:, :2]
    psi, rho, normal = _phase_statistics(setup, z)
    hits = tr.events.of("impact")
    out = dict(delta=delta, rho=rho, d_max=float(np.abs(normal).max()),
               d_mean=float(np.abs(normal).mean()), impacts_per_period=hits.size / count,
               max_impact_speed=float(tr.events.x_before[hits, 1].max()) if hits.size else 0.0,
               lyapunov=None, lyapunov_spread=None, points=z[-keep:], psi=psi[-keep:])
    if lyapunov_periods:
        spec = lyapunov_spectrum(setup.system, tr.x, p=setup.wall(delta),
                                 interval=setup.period,
                                 duration=lyapunov_periods * setup.period,
                                 integrator=INTEGRATOR)
        les = spec.exponents * setup.period
        out["lyapunov"] = np.delete(les, int(np.argmin(np.abs(les)))).tolist()
        out["lyapunov_spread"] = float(spec.spread(0.25).max() * setup.period)
    return out


def post_grazing_scan(deltas=DELTAS, **options) -> dict:
    """:func:`post_grazing_attractor` for every ``delta`` (minutes: cached by :func:`run`)."""
    setup = grazing_setup()
    return dict(sigma_g=setup.sigma_g, rho0=setup.rho,
                rows=[post_grazing_attractor(d, setup=setup, **options) for d in deltas])


def predicted_scan(deltas=DELTAS, *, transient: int = 3000, count: int = 20000,
                   lyapunov_iterations: int = 2000, keep: int = 400,
                   order: str = "linear") -> dict:
    """The attractor of the corrected map ``P₀ ∘ D`` for every ``delta``: the prediction.

    The same transient and number of recorded iterates as the direct simulation
    (:func:`post_grazing_attractor`), so that ``d_max`` — the largest distance, reached
    only when the orbit passes the middle of the narrow kick window — is sampled alike;
    the exponents come from ``lyapunov_iterations`` further iterates.

    Returns
    -------
    dict
        Per ``delta``: ``rho``, ``d_max``, ``d_mean`` as in :func:`post_grazing_attractor`,
        the map's Lyapunov exponents per iterate (Jacobians of ``D`` included), and the
        last ``keep`` points.
    """
    setup = grazing_setup()
    rows = []
    for delta in deltas:
        cmap = setup.corrected_map(delta, order)
        orbit = cmap.iterate(setup.section[0, :2], transient + count)[transient + 1:]
        psi, rho, normal = _phase_statistics(setup, orbit)
        spec = lyapunov_spectrum_map(cmap, orbit[-1], iterations=lyapunov_iterations)
        rows.append(dict(delta=delta, rho=rho, d_max=float(np.abs(normal).max()),
                         d_mean=float(np.abs(normal).mean()), lyapunov=spec.exponents.tolist(),
                         points=orbit[-keep:], psi=psi[-keep:]))
    return dict(sigma_g=setup.sigma_g, rho0=setup.rho, order=order, rows=rows)


#: name -> (function, default inputs) of every cached study of the chapter
STUDIES = {
    "paper3-post-grazing": (post_grazing_scan, {}),
    "paper3-predicted": (predicted_scan, {}),
}


def _inputs_digest(fn) -> str:
    """Hash of what a study depends on besides its arguments and the library
    (:func:`~walkerbook.studies.library_digest`): this module and the study's name."""
    return code_digest(sys.modules[__name__], fn.__name__)


def run(name: str) -> dict:
    """A study's result from the cache (computed and stored if absent); the key holds the
    study's arguments and a digest of the code it depends on."""
    return run_study(STUDIES, _inputs_digest, name)


if __name__ == "__main__":
    sys.exit(study_main(STUDIES, run, "compute and cache the paper-3 studies"))
