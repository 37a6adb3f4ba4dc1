"""Conformance of every model factory: derivative kernels and saltation-based monodromy
against finite differences, and the trivial multiplier 1 of the full monodromy."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.conformance import ConformanceError, check_kernels, check_monodromy
from walkerlab.models import (bouncing_ball, braille_printer, hopping_robot, period_one_orbits,
                              simplest_walker, stick_slip_cycle, stick_slip_oscillator)

TIGHT = {"rtol": 1e-12, "atol": 1e-14}


def garcia_case():
    system = simplest_walker()
    th, dth = wl.models.GARCIA_FIXED_POINT_0009
    z = np.array([th, dth, 2 * th, (1 - np.cos(2 * th)) * dth])
    pmap = wl.PoincareMap(system, "heelstrike", integrator=TIGHT)
    x_mid = wl.integrate(system, z, 1.0).x
    return system, pmap, wl.find_periodic_orbit(pmap, z).z, x_mid, ["gamma"]


def ball_case():
    system = bouncing_ball()
    x = period_one_orbits(0.12, 3 * np.pi, 0.5)[0]
    pmap = wl.PoincareMap(system, "impact", shift={"theta": 2 * np.pi}, t_max=10,
                          min_return_time=1e-2, integrator=TIGHT)
    x_mid = wl.integrate(system, x, 0.2).x
    return system, pmap, wl.find_periodic_orbit(pmap, x).z, x_mid, ["a", "omega", "r"]


def printer_case():
    """The unstable one-impact motion of the Braille printer, on its impact section (full
    state: the strobe event between impacts wraps the phase, so no shift is needed)."""
    system = braille_printer()
    strobe = wl.PoincareMap(system, "strobe", free=("x", "v"), t_max=60, integrator=TIGHT)
    orbit = wl.find_periodic_orbit(strobe, [-1.3019, 0.3548])
    x = next(e.x_after for e in orbit.trajectory.events if e.name == "impact")
    pmap = wl.PoincareMap(system, "impact", t_max=60, min_return_time=0.1, integrator=TIGHT)
    x_mid = wl.integrate(system, x, 1.0).x
    return system, pmap, wl.find_periodic_orbit(pmap, x).z, x_mid, ["sigma", "r", "zeta"]


def hopper_case():
    """The unstable period-1 hop of the robot, on its touchdown section. The foot's speed is
    left out: the plastic touchdown sets it to zero and stance keeps it there, so another
    value is not a state of the robot, and with the foot on the ground at liftoff a downward
    one touches down again at once: the map is not differentiable along it."""
    system = hopping_robot()
    strobe = wl.PoincareMap(system, "strobe", free=("y", "v", "yf", "vf"),
                            reference={"theta": 4.5}, t_max=5, integrator=TIGHT)
    orbit = wl.find_periodic_orbit(strobe, [0.2441, -0.0539, 0.0709, -0.2066])
    x = next(e.x_after for e in orbit.trajectory.events if e.name == "touchdown")
    pmap = wl.PoincareMap(system, "touchdown", s0={"contact": 1}, t_max=5,
                          min_return_time=0.01, free=("y", "v", "yf", "theta"), reference=x,
                          integrator=TIGHT)
    x_mid = orbit.x                                   # mid-flight
    return system, pmap, wl.find_periodic_orbit(pmap, x[[0, 1, 2, 4]]).z, x_mid, \
        ["ell", "k", "Fa"]


def stick_slip_case():
    """The block on the belt, on its sticking section (full state: after the reset the block
    moves with the belt and the anchor carries the slip force), from the exact cycle."""
    system = stick_slip_oscillator()
    m, k, c, vb, N, mus, mu, kt, ct = system.default_parameters()
    z = [stick_slip_cycle(system).x_stick, vb, -mu * N / kt]
    pmap = wl.PoincareMap(system, "stick", s0={"mode": 0, "sense": 1}, t_max=5,
                          min_return_time=0.01, integrator=TIGHT)
    x_mid = wl.integrate(system, z, 0.1, options=TIGHT).x          # sticking
    return (system, pmap, wl.find_periodic_orbit(pmap, z).z, x_mid,
            list(system.parameter_names))


FACTORIES = {"simplest_walker": garcia_case, "bouncing_ball": ball_case,
             "braille_printer": printer_case, "hopping_robot": hopper_case,
             "stick_slip_oscillator": stick_slip_case}

#: the difference step of the monodromy check where the default does not suit the model's
#: scales: the block's anchor stretch is about 3e-5 m, and the default step (6e-6 m, the
#: relative step with a floor of 1) moves its force by 12 % of the slip force, where the
#: map's curvature makes a truncation error of 2e-4; 1e-6 balances it with the noise (4e-7)
FD_STEP = {"stick_slip_oscillator": 1e-6}


@pytest.fixture(scope="module", params=sorted(FACTORIES))
def case(request):
    return FACTORIES[request.param]()


def test_derivative_kernels_match_finite_differences(case):
    system, _, _, x_mid, _ = case
    report = check_kernels(system, x_mid)
    assert report.errors, "the model provides no derivative kernels to check"
    report.assert_ok()


def test_saltation_monodromy_matches_finite_differences_of_the_return_map(case):
    system, pmap, z, _, params = case
    report = check_monodromy(pmap, z, params=params,
                             **({"fd_step": FD_STEP[system.name]} if system.name in FD_STEP
                                else {}))
    assert {"monodromy", "param_jacobian", "trivial_multiplier"} <= set(report.errors)
    report.assert_ok()


def test_full_monodromy_has_the_trivial_multiplier(case):
    _, pmap, z, _, _ = case
    orbit = wl.find_periodic_orbit(pmap, z)
    assert abs(orbit.trivial_multiplier - 1.0) < 1e-8
    # and the projected Jacobian has the matching zero multiplier
    assert np.min(np.abs(orbit.multipliers)) < 1e-8


def test_a_map_integrates_only_its_free_columns_of_the_monodromy():
    """The Jacobian from the free columns alone is the one from all of them (to round-off);
    only the map asked for all columns reports the full monodromy."""
    strobe = wl.PoincareMap(braille_printer(), "strobe", free=("x", "v"), t_max=60,
                            integrator=TIGHT)
    z = [-1.3019, 0.3548]
    part = strobe.evaluate(z, jacobian=True, params=["sigma"])
    full = strobe.with_full_monodromy().evaluate(z, jacobian=True, params=["sigma"])
    assert part.extra["trajectory"].stm.shape == (3, 2) and "monodromy" not in part.extra
    assert full.extra["monodromy"].shape == (3, 3) and not strobe.full_monodromy
    assert np.array_equal(part.image, full.image)
    scale = np.max(np.abs(full.jacobian))
    assert np.max(np.abs(part.jacobian - full.jacobian)) < 1e-13 * scale
    assert np.max(np.abs(part.extra["reduced_monodromy"] - full.extra["reduced_monodromy"])) \
        < 1e-13 * scale
    assert np.array_equal(part.param_jacobian, full.param_jacobian)


def test_a_wrong_kernel_fails_the_check():
    system = simplest_walker()

    @wl.kernels.reset_jac_kernel
    def wrong(i, x, s, p, G):
        G[:, :] = 0.0
        G[0, 0] = -1.0                        # the other rows are missing

    broken = wl.HybridSystem("broken", system.states, system.parameters, system.events,
                             system.rhs, system.events_kernel, system.reset, reset_jac=wrong)
    x = wl.integrate(system, [0.2, -0.2, 0.4, -0.016], 1.0).x
    with pytest.raises(ConformanceError, match="reset_jac"):
        check_kernels(broken, x).assert_ok()


def test_the_monodromy_check_differences_with_the_callers_step():
    # F(z) = z^3 / 3 + a z at z = 1: the central difference at step h is 1 + a + h^2 / 3
    cubic = wl.DiscreteMap(lambda z, p: z ** 3 / 3 + p[0] * z, 1, {"a": 0.5},
                           jacobian=lambda z, p: np.diag(z ** 2 + p[0]))
    coarse = check_monodromy(cubic, [1.0], rtol=1e-3, fd_step=0.03)
    assert coarse.errors["monodromy"] == pytest.approx(0.03 ** 2 / 3 / 1.5003, rel=1e-6)
    assert check_monodromy(cubic, [1.0], fd_step=1e-4).errors["monodromy"] < 1e-8
