"""Control through discontinuities (walkerlab.control): the linearisation against finite
differences of simulated returns and against the control probe's bouncing ball, gain design
against its definition, controlled simulations, basins, and the two paper-5 models."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab import control as C
from walkerlab.conformance import check_kernels
from walkerlab.models import (braille_printer, hopping_contact, hopping_robot,
                              impact_map_jacobian, period_one_orbits)
from walkerlab.numerics import central_difference

TIGHT = {"rtol": 1e-12, "atol": 1e-13}


# ---- the models' orbits ------------------------------------------------------------------

@pytest.fixture(scope="module")
def printer():
    system = braille_printer()
    pmap = wl.PoincareMap(system, "strobe", free=("x", "v"), t_max=60, integrator=TIGHT)
    stable = wl.find_periodic_orbit(pmap, [-2.0058, 1.2818])
    unstable = wl.find_periodic_orbit(pmap, [-1.3019, 0.3548])
    return system, pmap, stable, unstable


@pytest.fixture(scope="module")
def hopper():
    system = hopping_robot()
    pmap = wl.PoincareMap(system, "strobe", free=("y", "v", "yf", "vf"), s0=hopping_contact,
                          reference={"theta": 4.5}, t_max=5, integrator=TIGHT)
    return system, pmap, wl.find_periodic_orbit(pmap, [0.2441, -0.0539, 0.0709, -0.2066])


def test_printer_has_a_stable_and_an_unstable_one_impact_motion(printer):
    _, _, stable, unstable = printer
    for orbit in (stable, unstable):
        assert orbit.evaluation.extra["events"] == ["impact", "strobe"]
        assert orbit.time == pytest.approx(2 * np.pi / 1.8, rel=1e-12)
    assert stable.stable and stable.spectral_radius == pytest.approx(0.829553, abs=1e-5)
    assert unstable.n_unstable == 1 and unstable.spectral_radius == pytest.approx(1.303136,
                                                                                 abs=1e-5)
    assert np.linalg.norm(stable.z - unstable.z) > 0.5        # two distinct motions


def test_hopper_unstable_hop_is_a_flip_instability_with_one_touchdown(hopper):
    _, _, orbit = hopper
    assert orbit.evaluation.extra["events"] == ["touchdown", "liftoff", "strobe"]
    assert orbit.multipliers[0].real == pytest.approx(-1.4795, abs=1e-3)
    # the stance phase erases the foot state: two multipliers vanish
    assert np.sum(np.abs(orbit.multipliers) < 1e-8) == 2


def test_hopper_kernels_in_stance_and_pad_length_enters_only_touchdown(hopper):
    system, _, orbit = hopper
    stance = next(e for e in orbit.trajectory.events if e.name == "touchdown")
    x = wl.integrate(system, stance.x_after, 0.01, s0={"contact": 1}).x
    report = check_kernels(system, x, {"contact": 1})
    assert "event_grad[liftoff]" in report.errors and "event_grad[touchdown]" not in report.errors
    report.assert_ok()
    i = system.parameter_index("ell")
    for s in ({"contact": 0}, {"contact": 1}):
        assert not np.any(system.jacobian_p(orbit.x, s)[:, i])
        for event in system.event_names:
            assert not np.any(system.reset_jacobian_p(event, orbit.x, s)[:, i])
    assert system.event_gradient_p("touchdown", orbit.x)[i] == -1.0
    assert hopping_contact(stance.x_after, system.default_parameters()) == {"contact": 1}
    assert hopping_contact(orbit.x, system.default_parameters()) == {"contact": 0}


# ---- linearisation -----------------------------------------------------------------------

def test_A_and_b_equal_finite_differences_of_simulated_returns(printer, hopper):
    cases = [(C.ControlledMap(printer[1], "sigma"), printer[3]),
             (C.ControlledMap(hopper[1], "ell"), hopper[2])]
    for cmap, orbit in cases:
        lin = cmap.linearise(orbit)
        assert not lin.hidden_state
        A_fd = central_difference(lambda z: cmap.step(z, cmap.u_nominal), orbit.z)
        b_fd = central_difference(lambda u: cmap.step(orbit.z, u[0]), [cmap.u_nominal])[:, 0]
        assert np.allclose(lin.A, A_fd, atol=1e-6 * np.max(np.abs(A_fd)))
        assert np.allclose(lin.b, b_fd, atol=1e-6 * np.max(np.abs(b_fd)))
        assert np.allclose(lin.open_loop_multipliers, orbit.multipliers, atol=1e-9)


def test_section_that_moves_with_the_control_needs_its_coordinate(printer):
    system = printer[0]
    impact = wl.PoincareMap(system, "impact", free=("v", "theta"), reference={"x": 0.57})
    with pytest.raises(wl.ModelError, match="section_coordinate"):
        C.ControlledMap(impact, "sigma")
    with pytest.raises(wl.ModelError, match="does not depend"):
        C.ControlledMap(printer[1], "sigma", section_coordinate="theta")
    with pytest.raises(wl.ModelError, match="map coordinate"):
        C.ControlledMap(impact, "sigma", section_coordinate="v")
    cmap = C.ControlledMap(impact, "sigma", section_coordinate="x")
    assert cmap.lift([-0.7, 2.6], 0.61)[-1] == pytest.approx(0.61, abs=1e-15)


# ---- the control probe's bouncing ball: the persistent-parameter trap ---------------------

@pytest.fixture(scope="module")
def ball_impact():
    ball = wl.models.bouncing_ball()
    omega = 3 * np.pi
    x_u = next(x for x in period_one_orbits(0.12, omega, 0.5)
               if np.max(np.abs(np.linalg.eigvals(impact_map_jacobian(x[2], 0.12, omega, 0.5))))
               > 1)
    pmap = wl.PoincareMap(ball, "impact", free=("v", "theta"), reference={"y": x_u[0]},
                          shift={"theta": 2 * np.pi}, t_max=10, min_return_time=1e-2,
                          integrator=TIGHT)
    cmap = C.ControlledMap(pmap, "offset", section_coordinate="y")
    return cmap, x_u[1:], omega


def test_ball_impact_map_reproduces_the_probe_including_the_trap(ball_impact):
    cmap, z, omega = ball_impact
    lin = cmap.linearise(z)
    assert lin.hidden_state
    # a constant offset only translates the orbit: b0 = -b (the probe's finding)
    assert np.allclose(lin.b_prev, -lin.b, atol=1e-8)
    # the probe's b in (t, v) coordinates is (-0.229358, -2.103134); ours is (v, theta)
    assert lin.b[0] == pytest.approx(-2.103134, abs=2e-6)
    assert lin.b[1] / omega == pytest.approx(-0.229358, abs=2e-6)
    assert np.allclose(np.sort(np.abs(lin.open_loop_multipliers)), [0.142042, 1.760048],
                       atol=2e-6)
    # the probe's naive gain k = (2.923613 per s of impact time, 0.538024 per m/s)
    naive = lin.law([0.538024, 2.923613 / omega])
    assert np.allclose(np.sort(lin.naive_multipliers(naive).real), [-0.1, 0.2], atol=2e-5)
    predicted = lin.multipliers(naive)
    assert np.allclose(np.sort(predicted.real), [-1.371765, 0.148774, 1.322991], atol=1e-4)
    measured, _ = C.measure_multipliers(cmap, naive)
    assert C.multiplier_distance(predicted, measured) < 1e-6


def test_augmented_and_incremental_designs_fix_the_trap(ball_impact):
    cmap, z, _ = ball_impact
    lin = cmap.linearise(z)
    with pytest.raises(wl.ModelError, match="give 3 targets"):
        C.place_multipliers(lin, [0.2, -0.1])
    held = C.place_multipliers(lin, [0.2, -0.1, 0.0])
    inc = C.place_multipliers(lin, [0.2, -0.1], law="incremental")
    assert inc.kappa == 1.0 and held.kappa != 0.0
    for law, expected in ((held, [-0.1, 0.0, 0.2]), (inc, [-0.1, 0.2, 1.0])):
        assert np.allclose(np.sort(lin.multipliers(law).real), expected, atol=1e-9)
        measured, _ = C.measure_multipliers(cmap, law)
        assert C.multiplier_distance(lin.multipliers(law), measured) < 1e-6
    # small enough that the raised table never cuts through the departing ball
    run = C.simulate_control(cmap, z + [2e-3, 2e-4], 14, held)
    assert run.completed and run.distance(z)[-1] < 1e-8 * run.distance(z)[0]
    assert np.max(np.abs(run.u)) < 0.01


def test_incremental_law_is_refused_when_the_control_does_not_act_through_its_change(printer):
    impact = wl.PoincareMap(printer[0], "impact", free=("v", "theta"), reference={"x": 0.57},
                            t_max=60, integrator=TIGHT)
    cmap = C.ControlledMap(impact, "sigma", section_coordinate="x")
    z = next(e.x_after for e in printer[3].trajectory.events if e.name == "impact")[1:]
    lin = cmap.linearise(wl.find_periodic_orbit(impact, z))
    with pytest.raises(wl.ModelError, match="b_prev = -b"):
        C.place_multipliers(lin, [0.2, -0.1], law="incremental")


# ---- design, prediction and measurement on the two models --------------------------------

def test_placed_multipliers_are_measured_in_the_controlled_printer(printer):
    _, pmap, stable, unstable = printer
    cmap = C.ControlledMap(pmap, "sigma")
    for orbit, targets in ((unstable, [0.3, -0.2]), (stable, [1.3, 0.2])):
        lin = cmap.linearise(orbit)
        law = C.place_multipliers(lin, targets)
        assert np.allclose(np.sort(lin.multipliers(law).real), np.sort(targets), atol=1e-10)
        measured, J = C.measure_multipliers(cmap, law)
        assert J.shape == (2, 2)
        assert C.multiplier_distance(measured, targets) < 1e-7


def test_controlled_simulation_converges_or_diverges_as_predicted(printer):
    _, pmap, stable, unstable = printer
    cmap = C.ControlledMap(pmap, "sigma")
    law = C.place_multipliers(cmap.linearise(unstable), [0.3, -0.2])
    run = C.simulate_control(cmap, unstable.z + [0.01, -0.01], 16, law)
    d = run.distance(unstable.z)
    assert run.completed and run.active.all() and d[-1] < 1e-10
    assert d[-1] / d[-3] == pytest.approx(0.3 ** 2, rel=0.05)     # the slowest multiplier
    free = C.simulate_control(cmap, unstable.z + [0.01, -0.01], 16, None)
    assert free.distance(unstable.z)[-1] > 0.1 and np.all(free.u == cmap.u_nominal)
    destab = C.place_multipliers(cmap.linearise(stable), [1.3, 0.2])
    grow = C.simulate_control(cmap, stable.z + [1e-4, 0.0], 12, destab).distance(stable.z)
    assert grow[10] / grow[9] == pytest.approx(1.3, rel=0.02)


def test_hopper_controllable_part_and_placement(hopper):
    _, pmap, orbit = hopper
    cmap = C.ControlledMap(pmap, "ell")
    lin = cmap.linearise(orbit)
    with pytest.raises(wl.ModelError, match="can move 3 of the 4"):
        C.place_multipliers(lin, [0.3, -0.2])
    law = C.place_multipliers(lin, [0.3, -0.2, 0.1])
    predicted = lin.multipliers(law)
    assert np.sum(np.abs(predicted) < 1e-8) == 1                 # the uncontrollable zero
    measured, _ = C.measure_multipliers(cmap, law)
    assert C.multiplier_distance(predicted, measured) < 1e-6


def test_schedule_switches_laws_and_limit_clips_the_control(printer):
    _, pmap, stable, unstable = printer
    cmap = C.ControlledMap(pmap, "sigma")
    law = C.place_multipliers(cmap.linearise(unstable), [0.3, -0.2], limit=0.01)
    run = C.simulate_control(cmap, stable.z, 8, lambda k: law if k >= 4 else None)
    assert list(run.active) == [False] * 4 + [True] * 4
    assert np.all(np.abs(run.u - law.u_ref) <= 0.01 + 1e-15)
    assert np.allclose(run.z[:5], stable.z, atol=1e-9)
    assert run.time[-1] == pytest.approx(8 * 2 * np.pi / 1.8, rel=1e-12)


def test_root_locus_and_spectral_radius_minimum():
    A = np.array([[1.2, 1.0], [0.0, 0.5]])
    b = np.array([0.0, 1.0])
    lin = C.ControlLinearisation(A, b, np.zeros(2), np.zeros(2), 0.0, "u", ("a", "b"))
    law = C.place_multipliers(lin, [0.1, -0.1])
    locus = C.root_locus(lin, law, [0.0, 1.0])
    assert np.allclose(np.sort(np.abs(locus[0])), [0.5, 1.2])
    assert np.allclose(np.sort(locus[1].real), [-0.1, 0.1])
    # one-dimensional case with a known answer: rho(s) = |a + s k|, zero at s = -a / k
    lin1 = C.ControlLinearisation(np.array([[1.7]]), np.array([1.0]), np.zeros(1),
                                  np.zeros(1), 0.0, "u", ("a",))
    s, rho = C.minimise_spectral_radius(lin1, lin1.law([2.0]), (-3.0, 3.0), grid=61)
    assert s == pytest.approx(-0.85, abs=1e-8) and rho < 1e-8
    s2, rho2 = C.minimise_spectral_radius(lin, law, (0.0, 2.0))
    grid = np.linspace(0, 2, 401)
    assert rho2 <= min(np.max(np.abs(lin.multipliers(law.scaled(g)))) for g in grid) + 1e-12


def test_pole_placement_on_random_pairs_is_exact_and_deterministic():
    rng = np.random.default_rng(8)
    for n in (2, 3, 4):
        A = rng.normal(size=(n, n))
        b = rng.normal(size=n)
        lin = C.ControlLinearisation(A, b, np.zeros(n), np.zeros(n), 0.0, "u",
                                     tuple(f"z{i}" for i in range(n)))
        targets = [0.5, -0.3, 0.2 + 0.1j, 0.2 - 0.1j][:n] if n != 3 else [0.5, 0.1 + 0.2j,
                                                                            0.1 - 0.2j]
        law = C.place_multipliers(lin, targets)
        assert C.multiplier_distance(lin.multipliers(law), targets) < 1e-9
        assert np.array_equal(law.gain, C.place_multipliers(lin, targets).gain)
    companion = C.ControlLinearisation(np.array([[0.0, 1.0], [-0.5, 1.1]]),
                                       np.array([0.0, 1.0]), np.zeros(2), np.zeros(2), 0.0,
                                       "u", ("a", "b"))
    with pytest.raises(wl.ModelError, match="conjugate"):
        C.place_multipliers(companion, [0.1 + 0.2j, 0.3])
    uncontrollable = C.ControlLinearisation(np.diag([2.0, 0.5]), np.array([1.0, 0.0]),
                                            np.zeros(2), np.zeros(2), 0.0, "u", ("a", "b"))
    # the fixed multiplier is printed as the real number it is, not as (0.5+0j)
    with pytest.raises(wl.ModelError, match=r"can move 1 of the 2 \(the others stay at \[0\.5\]"):
        C.place_multipliers(uncontrollable, [0.1, 0.2])
    assert C.place_multipliers(uncontrollable, [0.1]).gain == pytest.approx([-1.9, 0.0])


def test_feedback_law_checks_and_multiplier_distance():
    with pytest.raises(wl.ModelError, match="finite"):
        C.FeedbackLaw([np.nan, 1.0], [0.0, 0.0], 0.0)
    with pytest.raises(wl.ModelError, match="reference point"):
        C.FeedbackLaw([1.0], [0.0, 0.0], 0.0)
    law = C.FeedbackLaw([2.0, 0.0], [1.0, 0.0], 0.5, kappa=1.0, limit=0.1)
    assert law.control([1.01, 5.0], 0.5) == pytest.approx(0.52)
    assert law.control([1.01, 5.0], 0.58) == pytest.approx(0.6)      # clipped
    assert C.multiplier_distance([1.0, 2j], [2.001j, 0.999]) == pytest.approx(1e-3)
    with pytest.raises(wl.ModelError, match="pair"):
        C.multiplier_distance([1.0], [1.0, 2.0])


def test_basin_of_the_stabilised_printer_motion(printer):
    _, pmap, _, unstable = printer
    cmap = C.ControlledMap(pmap, "sigma")
    law = C.place_multipliers(cmap.linearise(unstable), [0.3, -0.2], limit=0.05)
    x0, v0 = unstable.z
    basin = C.basin_of_attraction(cmap, law, ("x", "v"),
                                  ([x0 - 0.02, x0, x0 + 0.02], [v0 - 0.02, v0 + 0.02]),
                                  cycles=40, tol=1e-8)
    assert basin.converged.shape == (2, 3) and basin.converged.all()
    assert np.all((basin.returns > 0) & (basin.returns <= 40)) and not basin.failed.any()
    free = C.basin_of_attraction(cmap, None, ("x", "v"), ([x0 + 0.02], [v0]), cycles=40,
                                 tol=1e-8, z_ref=unstable.z, escape=0.5)
    assert not free.converged.any() and free.fraction == 0.0
    with pytest.raises(wl.ModelError, match="map coordinates"):
        C.basin_of_attraction(cmap, law, ("x", "theta"), ([0.0], [0.0]))
