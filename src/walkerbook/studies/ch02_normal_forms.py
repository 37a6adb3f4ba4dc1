"""Paper 2 (normal forms near infinite foot width): the computations behind the chapter.

The 2D symmetric gait is an exact gait of the extended 2D walker for every foot width; its
half map (with the mirror) has a heading multiplier that tends to −1 as the feet widen (the
planar walker keeps any heading). Every function returns JSON-ready data, stored with
:func:`walkerbook.cache.cached` under a hash of its inputs, the code it depends on (the
walker models, gaits, the normal-form module) and the stored gaits. Recompute them with::

    .venv/bin/python -m walkerbook.studies.ch02_normal_forms          # writes data/cache/paper2-*.json

The map is :class:`walkerlab.walkers.foot_width.FootWidthMap` with the parameter ``ε = 1/w`` (foot
half-width ``w``, m); all Jacobians are central differences of it (the variational
equations blow up (NaN) with the explicit integrator at ``w = 10 m`` and beyond, plain
evaluations do not).
"""

from __future__ import annotations

import sys

import numpy as np

from walkerlab.analysis.normal_forms import CentreManifold, centre_manifold
from walkerlab.analysis.orbits import find_periodic_orbit, multipliers_of
from walkerlab.errors import WalkerlabError
from walkerlab.walkers.foot_width import FootWidthMap
from walkerlab.walkers.gaits import load_gait
from walkerlab.walkers.model import extended_2d_walker, walker_2d
from walkerlab.walkers.gaits import embed_2d_state
from . import code_digest, compute_studies, constants_of, run_study, study_main, upstream_keys
from .ch01_transitions import _inputs_digest as _paper1_digest

__all__ = ["EXPANSION", "WIDTHS", "gait_map", "lateral_multipliers", "lateral_jacobian",
           "normal_form", "width_scan", "slow_multiplier_scan", "heading_steps", "manifold",
           "ASYMMETRY", "asymmetric_normal_form", "asymmetric_manifold", "asymmetric_drift",
           "asymmetric_gait", "STUDIES", "run", "compute_all"]

#: expansion point and finite-difference choices of the walker's normal form
EXPANSION = dict(eps0=0.5, steps=(0.02, 0.05), levels=3, order=3)

#: expansion of the stride map in the inverse foot half-width and the asymmetry (m)
ASYMMETRY = dict(eps0=0.5, steps=(0.02, 0.05, 0.002), levels=3, order=2)

#: foot half-widths (m) of the comparisons with full simulations
WIDTHS = (4.0, 3.0, 2.0, 1.5, 1.2, 1.0, 0.84, 0.7, 0.6, 0.5, 0.4, 0.3, 0.25, 0.2)


def gait_map(foot_half_width: float, symmetric: bool = True):
    """The extended 2D walker's :class:`~walkerlab.walkers.foot_width.FootWidthMap` and the 2D symmetric
    gait in its coordinates (a fixed point for every foot width)."""
    rec = load_gait("2d_symmetric")
    w3 = extended_2d_walker(foot_half_width=foot_half_width)
    x3 = embed_2d_state(walker_2d(), np.array(rec.x), w3)
    fmap = FootWidthMap(w3, x3, symmetric=symmetric)
    return fmap, fmap.coordinates_of(x3)


def lateral_multipliers(fmap: FootWidthMap, jacobian: np.ndarray) -> tuple:
    """Multipliers of the planar and lateral blocks of a Jacobian at a planar gait (split by
    :meth:`~walkerlab.walkers.foot_width.FootWidthMap.sagittal_reflection`), by decreasing modulus."""
    vals, vecs = np.linalg.eigh(fmap.sagittal_reflection())
    out = []
    for sign in (1.0, -1.0):
        B = vecs[:, np.abs(vals - sign) < 0.5]
        out.append(multipliers_of(B.T @ jacobian @ B)[0])
    return tuple(out)


def _convergence(cm: CentreManifold) -> dict:
    """The Richardson tableau of every reduced coefficient (see
    :meth:`~walkerlab.CentreManifold.tableau`), keyed by the exponents joined with commas."""
    return {",".join(map(str, e)): dict(steps=tc.steps.tolist(), table=cm.tableau(e)[..., 0])
            for tc in cm.taylor for e in tc.monomials}


def normal_form(eps0: float = EXPANSION["eps0"], steps=EXPANSION["steps"],
                levels: int = EXPANSION["levels"], order: int = EXPANSION["order"]) -> dict:
    """Centre-manifold reduction of the half map at the 2D gait, foot half-width ``1/eps0``,
    with the unfolding parameter ``ε``: the centre coordinate is the heading (normalised on
    ``q5``), the tables show the Richardson convergence of each reduced coefficient."""
    fmap, z0 = gait_map(1.0 / eps0)
    J = fmap.evaluate(z0, (eps0, 0.0), jacobian=True).jacobian
    cm = centre_manifold(fmap, z0, ["inverse_foot_half_width"], p=(eps0, 0.0), centre=1,
                         normalize=fmap.coordinate_names.index("q5"), steps=steps,
                         levels=levels, order=order, jacobian=J)
    convergence = _convergence(cm)
    planar, lateral = lateral_multipliers(fmap, J)
    return dict(manifold=cm.as_dict(), convergence=convergence, eps0=eps0,
                coordinates=list(fmap.coordinate_names), multipliers=multipliers_of(J)[0],
                planar=planar, lateral=lateral, evaluations=cm.evaluations)


def lateral_jacobian(fmap: FootWidthMap, z, p, step: float = 1e-5) -> np.ndarray:
    """Central-difference Jacobian of the map restricted to the lateral subspace (the −1
    eigenspace of the sagittal reflection, invariant at a planar gait), in an orthonormal
    basis of it: 2 × 7 evaluations instead of 2 × 21 for the full Jacobian."""
    vals, vecs = np.linalg.eigh(fmap.sagittal_reflection())
    B = vecs[:, vals < 0]
    z = np.asarray(z, dtype=float)
    cols = [B.T @ (fmap(z + step * b, p) - fmap(z - step * b, p)) / (2 * step) for b in B.T]
    return np.stack(cols, axis=1)


def width_scan(widths=WIDTHS) -> dict:
    """Per foot half-width: the multipliers of the 2D gait's half map (Jacobian by central
    differences), split into planar and lateral blocks; the lateral block holds the slow
    heading multiplier and the fast lateral ones."""
    fmap, z0 = gait_map(1.0)
    rows = []
    for w in widths:
        ev = fmap.evaluate(z0, (1.0 / w, 0.0), jacobian=True)
        planar, lateral = lateral_multipliers(fmap, ev.jacobian)
        k = int(np.argmin(np.abs(lateral + 1.0)))
        rows.append(dict(foot_half_width=w, eps=1.0 / w, planar=planar, lateral=lateral,
                         slow=lateral[k].real, fast=np.delete(lateral, k).astype(complex),
                         residual=float(np.max(np.abs(ev.image - z0)))))
    return dict(rows=rows)


def slow_multiplier_scan(eps=tuple(np.round(np.arange(0.1, 2.01, 0.025), 4))) -> dict:
    """The lateral multipliers on a fine grid of ``ε = 1/w`` (lateral-block Jacobians):
    resolves how the heading multiplier's small deviation from −1 depends on the width."""
    fmap, z0 = gait_map(1.0)
    rows = []
    for e in eps:
        mu = multipliers_of(lateral_jacobian(fmap, z0, (e, 0.0)))[0]
        k = int(np.argmin(np.abs(mu + 1.0)))
        rows.append(dict(eps=float(e), lateral=mu, slow=mu[k].real))
    return dict(rows=rows)


def manifold() -> CentreManifold:
    """The stored normal form (:func:`normal_form` through the cache)."""
    return CentreManifold.from_dict(run("paper2-normal-form")["manifold"])


def heading_steps(widths=WIDTHS, headings=(0.05, 0.1, 0.2)) -> dict:
    """One half step of the full walker from the gait displaced along the centre (heading)
    eigenvector of the normal form by ``u`` (rad), for each width: the heading after the
    step by simulation (``q5`` of the image, mirror undone), to compare with the reduced map."""
    cm = manifold()
    fmap, _ = gait_map(1.0)
    iq5 = fmap.coordinate_names.index("q5")
    rows = []
    for w in widths:
        for u in headings:
            z = cm.z0 + cm.V_c[:, 0] * u
            try:
                image = fmap(z, (1.0 / w, 0.0))
                rows.append(dict(foot_half_width=w, heading=float(z[iq5]), u=u,
                                 heading_after=float(-image[iq5])))
            except WalkerlabError as exc:
                rows.append(dict(foot_half_width=w, heading=float(z[iq5]), u=u,
                                 failed=str(exc)))
    return dict(rows=rows)


def asymmetric_normal_form(eps0: float = ASYMMETRY["eps0"], steps=ASYMMETRY["steps"],
                           levels: int = ASYMMETRY["levels"],
                           order: int = ASYMMETRY["order"]) -> dict:
    """Centre-manifold reduction of the *stride* map (no mirror: a walker with ``asymmetry``
    ``μ ≠ 0`` is not mirror-symmetric) at the 2D gait, with the unfolding parameters ``ε``
    and ``μ``: ``u ↦ λ_s u + β μ + ...`` gives the heading drift per stride of a slightly
    asymmetric walker and its straight gaits at an angle."""
    fmap, z0 = gait_map(1.0 / eps0, symmetric=False)
    J = fmap.evaluate(z0, (eps0, 0.0), jacobian=True).jacobian
    cm = centre_manifold(fmap, z0, ["inverse_foot_half_width", "asymmetry"], p=(eps0, 0.0),
                         centre=1, normalize=fmap.coordinate_names.index("q5"), steps=steps,
                         levels=levels, order=order, jacobian=J)
    return dict(manifold=cm.as_dict(), convergence=_convergence(cm), eps0=eps0,
                multipliers=multipliers_of(J)[0], evaluations=cm.evaluations)


def asymmetric_manifold() -> CentreManifold:
    """The stored stride-map normal form in ``(ε, μ)``."""
    return CentreManifold.from_dict(run("paper2-asymmetric-normal-form")["manifold"])


def asymmetric_drift(widths=WIDTHS, asymmetries=(1e-3, 1e-2)) -> dict:
    """One stride of the asymmetric walker from the symmetric 2D gait: the heading after it
    (the drift per stride) by simulation, per width and asymmetry (m)."""
    cm = asymmetric_manifold()
    fmap, z0 = gait_map(1.0, symmetric=False)
    iq5 = fmap.coordinate_names.index("q5")
    rows = []
    for w in widths:
        for mu in asymmetries:
            image = fmap(z0, (1.0 / w, mu))
            rows.append(dict(foot_half_width=w, asymmetry=mu, heading_after=float(image[iq5]),
                             u_after=float(cm.centre_coordinates(image)[0])))
    return dict(rows=rows)


def asymmetric_gait(asymmetry: float = 1e-4) -> dict:
    """The straight gait of the asymmetric walker at the expansion width: the fixed point
    ``u*`` of the reduced stride map, and the full stride map's fixed point found by Newton
    shooting from the predicted manifold point."""
    cm = asymmetric_manifold()
    eps0 = run("paper2-asymmetric-normal-form")["eps0"]
    fmap, _ = gait_map(1.0 / eps0, symmetric=False)
    iq5 = fmap.coordinate_names.index("q5")
    pred = cm.fixed_points([0.0, asymmetry])
    u = float(pred[np.argmin(np.abs(pred))])
    z = cm.manifold_point([u], [0.0, asymmetry])
    try:
        orbit = find_periodic_orbit(fmap, z, (eps0, asymmetry), tol=1e-9, max_iter=6)
    except WalkerlabError as exc:
        return dict(asymmetry=asymmetry, predicted=u, predicted_q5=float(z[iq5]), failed=str(exc))
    return dict(asymmetry=asymmetry, predicted=u, predicted_q5=float(z[iq5]),
                found_q5=float(orbit.z[iq5]), found_u=float(cm.centre_coordinates(orbit.z)[0]),
                multipliers=orbit.multipliers, residual=orbit.residual,
                iterations=orbit.iterations)


#: name -> (function, default inputs) of every cached study of the chapter
STUDIES = {
    "paper2-normal-form": (normal_form, {}),
    "paper2-widths": (width_scan, {}),
    "paper2-slow-multiplier": (slow_multiplier_scan, {}),
    "paper2-heading-steps": (heading_steps, {}),
    "paper2-asymmetric-normal-form": (asymmetric_normal_form, {}),
    "paper2-asymmetric-drift": (asymmetric_drift, {}),
    "paper2-asymmetric-gait": (asymmetric_gait, {}),
}


#: the studies whose stored results a study loads (their full keys are part of its digest)
STUDY_UPSTREAM = {"heading_steps": ("paper2-normal-form",),
                  "asymmetric_drift": ("paper2-asymmetric-normal-form",),
                  "asymmetric_gait": ("paper2-asymmetric-normal-form",)}


def _inputs_digest(fn) -> str:
    """Paper 1's digest (the study's code and constants, the stored gaits) plus this module's
    helpers and the normal-form studies that the others start from, with the constants the
    helpers use, and the keys of the studies whose results it loads (the library is in every
    study's key: :func:`~walkerbook.studies.library_digest`)."""
    helpers = (gait_map, lateral_multipliers, lateral_jacobian, _convergence, manifold,
               normal_form, asymmetric_manifold, asymmetric_normal_form)
    upstream = STUDY_UPSTREAM.get(fn.__name__, ())
    return code_digest(_paper1_digest(fn), *helpers, constants_of(*helpers),
                       *([upstream_keys("ch02_normal_forms", *upstream)] if upstream else []))


def run(name: str) -> dict:
    """A study's result from the cache (computed and stored if absent)."""
    return run_study(STUDIES, _inputs_digest, name)


def compute_all(names=None) -> None:
    """Compute (or load) the studies, by default all of them in table order."""
    compute_studies(run, names or list(STUDIES))


def main(argv=None) -> int:
    return study_main(STUDIES, run, "compute and cache the paper-2 studies", argv)


if __name__ == "__main__":
    sys.exit(main())
