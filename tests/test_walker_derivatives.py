"""The walkers' analytic derivative kernels (∂f/∂x, event gradients, reset Jacobians)
against central differences, for every variant and every discrete mode of the force laws."""

import dataclasses

import numpy as np
import pytest

from walkerlab.conformance import check_kernels
from walkerlab.gaits import load_gait, stride_map
from walkerlab.models.walker import (extended_2d_walker, planar_walker, walker_2d, walker_3d)
from walkerlab.reference_gaits import embed_2d_state

# a separate knee rebound damping, so that the knees' rebound/recompress events exist
SPLIT = dict(c_knee_rebound=7.0, c_ground_rebound=30.0)

VARIANTS = {
    "2d": lambda: walker_2d(**SPLIT),
    "planar": lambda: planar_walker(heading=0.1, **SPLIT),
    "extended2d": lambda: extended_2d_walker(foot_half_width=0.1, **SPLIT),
    "3d_toe_line": lambda: walker_3d(hip_half_width=0.06, foot_half_width=0.07, **SPLIT),
    "3d_heels": lambda: walker_3d(hip_half_width=0.06, foot_half_width=0.07, heels=True,
                                  **SPLIT),
}


def _states(w, rng, count=3):
    """States near the 2D gait, moved off the plane and perturbed, with random anchors."""
    w2 = walker_2d()
    base = np.array(load_gait("2d_symmetric").x)
    x0 = embed_2d_state(w2, base, w) if w.nq != w2.nq else base.copy()
    for _ in range(count):
        x = x0 + rng.normal(scale=0.05, size=w.n)
        x[w.nq:2 * w.nq] += rng.normal(scale=0.5, size=w.nq)
        yield x


@pytest.fixture(scope="module", params=sorted(VARIANTS))
def walker(request):
    return VARIANTS[request.param]()


def test_every_derivative_kernel_matches_central_differences_in_every_mode(walker):
    rng = np.random.default_rng(11)
    npt = 2 * walker.points_per_foot
    worst = {}
    for x in _states(walker, rng):
        for contact in (0, 1, 2):
            for knee in (0, 1, 2):
                s = np.array([contact] * npt + [knee, knee], dtype=np.int64)
                s[0] = (contact + 1) % 3            # the feet in different modes
                report = check_kernels(walker, x, s, rtol=1e-6)
                report.assert_ok()
                for name, err in report.errors.items():
                    worst[name.split("[")[0]] = max(worst.get(name.split("[")[0], 0.0), err)
    assert set(worst) == {"jac", "event_grad", "reset_jac"}
    assert worst["jac"] < 1e-6


def test_every_event_gradient_is_checked_somewhere(walker):
    """Each event is defined (not nan) in at least one of the discrete states checked."""
    x = next(_states(walker, np.random.default_rng(2), count=1))
    npt = 2 * walker.points_per_foot
    seen = set()
    for contact in (0, 1, 2):
        for knee in (0, 1, 2):
            s = np.array([contact] * npt + [knee, knee], dtype=np.int64)
            seen |= {n for n, v in zip(walker.event_names, walker.h(x, s)) if np.isfinite(v)}
    assert seen == set(walker.event_names)


def test_variational_monodromy_with_analytic_and_numerical_jacobians_agree():
    """The half map's Jacobian from the analytic kernels equals the one from the
    integrator's finite-difference Jacobians (to their truncation error)."""
    rec = load_gait("2d_symmetric")
    w = walker_2d()
    numerical = dataclasses.replace(w, jac=None, event_grad=None, reset_jac=None)
    z = np.array(rec.x)
    J = {}
    for label, system in (("analytic", w), ("numerical", numerical)):
        half = stride_map(system, symmetric=True, reference=z,
                          integrator={"rtol": 1e-11, "atol": 1e-13})
        J[label] = half.evaluate(z[half.free], jacobian=True).jacobian
    assert np.max(np.abs(J["analytic"] - J["numerical"])) < 1e-5 * np.max(np.abs(J["analytic"]))
    assert not np.array_equal(J["analytic"], J["numerical"])    # really two paths


def test_removing_the_kernels_falls_back_to_finite_differences():
    w = walker_2d()
    bare = dataclasses.replace(w, jac=None, event_grad=None, reset_jac=None)
    assert check_kernels(bare, np.array(load_gait("2d_symmetric").x)).errors == {}
