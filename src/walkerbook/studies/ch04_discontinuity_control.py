"""Paper 5 (control through discontinuities): the models' periodic motions and the basin
studies behind the chapter.

:func:`printer` and :func:`hopper` set up the two models on their stroboscopic sections with
their periodic motions; the basins of attraction on fine grids take minutes, so the chapter
loads them with :func:`run` (stored by :func:`walkerbook.studies.run_study` in ``data/cache/``
under a hash of their inputs and of the code they run) and recomputes a few points live.
Recompute them with::

    .venv/bin/python -m walkerbook.studies.ch04_discontinuity_control          # writes data/cache/paper5-*.json
"""

from __future__ import annotations

import sys
from types import SimpleNamespace

import numpy as np

from walkerlab.analysis.orbits import find_periodic_orbit
from walkerlab.analysis.poincare import PoincareMap
from walkerlab.control.discontinuity import ControlledMap, place_multipliers
from walkerlab.control.simulation import basin_of_attraction
from walkerlab.models.braille_printer import braille_printer
from walkerlab.models.hopping_robot import hopping_contact, hopping_robot
from . import code_digest, run_study, study_main

__all__ = ["INTEGRATOR", "printer", "hopper", "printer_basins", "hopper_basins", "STUDIES",
           "run"]

#: integrator tolerances of every return map of the chapter
INTEGRATOR = {"rtol": 1e-10, "atol": 1e-12}

#: starting guesses of the motions on the sections (refined by Newton's method)
PRINTER_GUESSES = {"stable": (-2.0058, 1.2818), "unstable": (-1.3019, 0.3548)}
HOPPER_GUESSES = {20.0: (0.2754, -0.2901, 0.0943, 0.1405), 26.5: (0.2441, -0.0539, 0.0709,
                                                               -0.2066)}


def printer(**parameters) -> SimpleNamespace:
    """The Braille printer on its stroboscopic section with its two one-impact motions.

    Parameters
    ----------
    **parameters
        Overrides of :func:`~walkerlab.models.braille_printer` defaults (the guesses are for
        the defaults).

    Returns
    -------
    SimpleNamespace
        ``system``, ``pmap`` (section ``strobe``, coordinates ``x, v``), ``cmap`` (control
        ``sigma``), ``stable`` and ``unstable`` (:class:`~walkerlab.PeriodicOrbit`).
    """
    system = braille_printer(**parameters)
    pmap = PoincareMap(system, "strobe", free=("x", "v"), t_max=60.0, integrator=INTEGRATOR)
    orbits = {k: find_periodic_orbit(pmap, z) for k, z in PRINTER_GUESSES.items()}
    return SimpleNamespace(system=system, pmap=pmap, cmap=ControlledMap(pmap, "sigma"),
                           **orbits)


def hopper(omega: float, **parameters) -> SimpleNamespace:
    """The hopping robot on its stroboscopic section (mid-flight) with its period-1 hop.

    Parameters
    ----------
    omega : float
        Actuator frequency (rad/s): 20 (a stable hop) or 26.5 (an unstable one, beyond the
        period doubling at 24.7 rad/s) have stored guesses.
    **parameters
        Other overrides of :func:`~walkerlab.models.hopping_robot` defaults.

    Returns
    -------
    SimpleNamespace
        ``system``, ``pmap`` (section ``strobe``, coordinates ``y, v, yf, vf``), ``cmap``
        (control ``ell``) and ``orbit``.
    """
    system = hopping_robot(omega=omega, **parameters)
    theta_s = system.default_parameters()[system.parameter_index("theta_s")]
    pmap = PoincareMap(system, "strobe", free=("y", "v", "yf", "vf"), s0=hopping_contact,
                       reference={"theta": theta_s}, t_max=5.0, integrator=INTEGRATOR)
    orbit = find_periodic_orbit(pmap, HOPPER_GUESSES[omega])
    return SimpleNamespace(system=system, pmap=pmap, cmap=ControlledMap(pmap, "ell"),
                           orbit=orbit)


def _basins(cmap, lin, axes, values, targets, limits, **options) -> dict:
    return {f"limit {lim:g}": basin_of_attraction(
        cmap, place_multipliers(lin, targets, limit=lim), axes, values, **options).converged
        for lim in limits}


def printer_basins(n: int = 51, x=(-4.0, 0.5), v=(-3.0, 3.0), limits=(0.02, 0.1),
                   targets=(0.3, -0.2), cycles: int = 80, tol: float = 1e-6,
                   escape: float = 10.0) -> dict:
    """Basins on the ``(x, v)`` slice of the printer's section: of the stable motion without
    control, and of the unstable motion stabilised (multipliers ``targets``) for each gap
    range ``limits``.

    Returns
    -------
    dict
        ``x``, ``v`` (grid values), ``stable``, ``unstable`` (the motions), ``uncontrolled``
        and ``controlled`` (name -> boolean grid, rows along ``v``).
    """
    setup = printer()
    xs, vs = np.linspace(*x, n), np.linspace(*v, n)
    options = dict(cycles=cycles, tol=tol, escape=escape)
    free = basin_of_attraction(setup.cmap, None, ("x", "v"), (xs, vs), z_ref=setup.stable.z,
                               **options)
    controlled = _basins(setup.cmap, setup.cmap.linearise(setup.unstable), ("x", "v"),
                         (xs, vs), targets, limits, **options)
    return dict(x=xs, v=vs, stable=setup.stable.z, unstable=setup.unstable.z,
                uncontrolled=free.converged, controlled=controlled)


def hopper_basins(n: int = 41, dy=(-0.04, 0.06), dv=(-1.0, 1.0), limits=(0.002, 0.01),
                  targets=(0.3, -0.2, 0.1), cycles: int = 80, tol: float = 1e-6,
                  escape: float = 1.0) -> dict:
    """Basins of the stabilised unstable hop (ω = 26.5 rad/s) on the slice of body height and
    velocity ``(y, v)`` through the hop (foot state held), for each pad-length range.

    Returns
    -------
    dict
        ``y``, ``v`` (grid values), ``orbit`` and ``controlled`` (name -> boolean grid).
    """
    setup = hopper(26.5)
    z = setup.orbit.z
    ys, vs = z[0] + np.linspace(*dy, n), z[1] + np.linspace(*dv, n)
    controlled = _basins(setup.cmap, setup.cmap.linearise(setup.orbit), ("y", "v"), (ys, vs),
                         targets, limits, cycles=cycles, tol=tol, escape=escape)
    return dict(y=ys, v=vs, orbit=z, controlled=controlled)


#: name -> (function, default inputs) of every cached study of the chapter
STUDIES = {
    "paper5-printer-basins": (printer_basins, {}),
    "paper5-hopper-basins": (hopper_basins, {}),
}


def _inputs_digest(fn) -> str:
    """Hash of what a study depends on besides its arguments and the library
    (:func:`~walkerbook.studies.library_digest`): this module and the study's name."""
    return code_digest(sys.modules[__name__], fn.__name__)


def run(name: str) -> dict:
    """A study's result from the cache (computed and stored if absent)."""
    return run_study(STUDIES, _inputs_digest, name)


if __name__ == "__main__":
    sys.exit(study_main(STUDIES, run, "compute and cache the paper-5 studies"))
