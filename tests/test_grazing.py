"""Grazing tools: the impacting van der Pol model's kernels and monodromy, the discontinuity
mapping against the closed-form zero-time map of a harmonic oscillator, the corrected
stroboscopic map against direct simulation, grazing location, and the reduced maps."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.conformance import check_kernels, check_monodromy
from walkerlab.errors import ModelError
from walkerlab.models import van_der_pol_impact
from walkerlab.numerics import central_difference

TIGHT = {"method": "dop853", "rtol": 1e-12, "atol": 1e-14}
T = 2 * np.pi / 1.618


@pytest.fixture(scope="module")
def vdp():
    return van_der_pol_impact()


def test_model_kernels_and_impacting_monodromy(vdp):
    check_kernels(vdp, [1.3, 0.7, 0.4], p={"sigma": 2.0}).assert_ok()
    x = wl.integrate(vdp, [1.5, 0.0, 0.0], 60 * T, p={"sigma": 2.0}, save_steps=False).x
    pmap = wl.PoincareMap(vdp, "strobe", free=["x", "v"], reference={"theta": 0.0},
                          p={"sigma": 2.0}, t_max=2 * T, integrator=TIGHT)
    z = x[:2]
    while "impact" not in pmap.evaluate(z).extra["events"]:   # an iterate with an impact
        z = pmap(z)
    report = check_monodromy(pmap, z, params=["A", "r", "sigma"])
    # the section fixes theta, which is not a map coordinate: the trivial-multiplier
    # check of the reduced monodromy does not apply to a stroboscopic map, and says so
    report.assert_ok()
    assert report.errors["monodromy"] < 1e-6 and report.errors["param_jacobian"] < 1e-6
    assert "trivial_multiplier" in report.skipped and "trivial_multiplier" not in report.errors
    with pytest.raises(ModelError, match="restitution"):
        van_der_pol_impact(r=1.5)


def exact_zero_time_map(x, v, sigma, r):
    """Zero-time map of x'' = -x with a wall at sigma, in closed form (phase-plane rotation)."""
    R = np.hypot(x, v)
    alpha = np.arctan2(-v, x)                 # x = R cos(alpha), v = -R sin(alpha)
    beta = np.arccos(sigma / R)
    t1 = -beta - alpha                        # impact time (negative: already happened)
    xi, vi = sigma, -r * R * np.sin(beta)     # just after the impact
    tau = -t1                                 # flow back by t1 without the wall
    return np.array([xi * np.cos(tau) + vi * np.sin(tau), -xi * np.sin(tau) + vi * np.cos(tau)])


def test_discontinuity_mapping_orders_against_the_closed_form():
    system = van_der_pol_impact(eps=0.0, A=0.0, r=0.8, sigma=1.0)
    errors = {}
    for order in ("sqrt", "linear"):
        dmap = wl.ImpactDiscontinuityMapping(system, "impact", [1.0, 0.0, 0.0], order=order)
        assert abs(dmap.acceleration - 1.0) < 1e-8         # a = sigma for x'' = -x
        assert np.allclose(dmap.jump, [0.0, -1.8, 0.0], atol=1e-8)
        errs = []
        for d in (1e-4, 1e-6):
            R = 1.0 + d
            worst = 0.0
            for alpha in np.linspace(-0.5, 0.5, 11) * np.sqrt(2 * d):
                x, v = R * np.cos(alpha), -R * np.sin(alpha)
                exact = exact_zero_time_map(x, v, 1.0, 0.8)
                worst = max(worst, np.max(np.abs(dmap([x, v, 0.0])[:2] - exact)))
            errs.append(worst / d)
        errors[order] = errs
    # the square-root order errs by O(h_min); the linear order by o(h_min)
    assert 0.05 < errors["sqrt"][1] < 10 and errors["sqrt"][0] / errors["sqrt"][1] < 2
    assert errors["linear"][1] < 0.02 * errors["sqrt"][1]
    assert errors["linear"][0] > 3 * errors["linear"][1]   # ~ sqrt(d) relative decay


def test_discontinuity_mapping_is_identity_without_impact_and_its_jacobian(vdp):
    dmap = wl.ImpactDiscontinuityMapping(vdp, "impact", [2.0, 0.0, 0.3], p={"sigma": 2.0})
    clear = np.array([1.99, 0.01, 0.3])
    assert np.array_equal(dmap(clear), clear)
    x = np.array([1.999, 0.1, 0.3])                       # h_min < 0: an impact
    assert dmap.h_min(x) < 0
    fd = central_difference(dmap, x)
    assert np.allclose(dmap.jacobian(x), fd, rtol=1e-3, atol=1e-6)   # FD truncation ~ 5e-4
    sqrt_order = wl.ImpactDiscontinuityMapping(vdp, "impact", [2.0, 0.0, 0.3],
                                               p={"sigma": 2.0}, order="sqrt")
    assert np.allclose(sqrt_order.jacobian(x), central_difference(sqrt_order, x), rtol=1e-3,
                       atol=1e-6)
    with pytest.raises(ModelError, match="normal acceleration"):
        wl.ImpactDiscontinuityMapping(vdp, "impact", [-2.0, 0.0, 0.0], p={"sigma": -2.0})
    with pytest.raises(ModelError, match="order"):
        wl.ImpactDiscontinuityMapping(vdp, "impact", [2.0, 0.0, 0.3], order="cubic")


def test_locate_grazing_on_a_synthetic_apex_curve():
    rng = np.random.default_rng(3)
    th = rng.uniform(0, 2 * np.pi, 3000)
    x = 2.0 - 0.1 * (1 - np.cos(th - 1.0)) + 0.01 * np.sin(2 * (th - 1.0)) ** 3
    ext = np.stack([x, np.zeros_like(th), th], axis=1)
    gp = wl.locate_grazing(ext, coordinate=0, phase=2)
    assert abs(gp.value - 2.0) < 1e-8 and abs(gp.phase - 1.0) < 1e-3
    assert gp.value >= gp.sampled_max
    assert abs(gp.curvature + 0.1) < 1e-4
    with pytest.raises(ModelError, match="extrema"):
        wl.locate_grazing(ext[:5], coordinate=0, phase=2)


def test_corrected_map_predicts_the_impacting_stroboscopic_map(vdp):
    """P0 ∘ D against the flow with the wall, for the deepest pass through the window."""
    free_p = {"sigma": 10.0}
    x = wl.integrate(vdp, [2.0, 0.0, 0.0], 400 * T, p=free_p, save_steps=False).x
    _, traj = wl.stroboscopic_samples(vdp, x, T, 3000, p=free_p)
    gp = wl.locate_grazing(traj.events.x_before[traj.events.of("apex")], coordinate=0, phase=2)
    theta_m = np.mod(gp.phase - np.pi, 2 * np.pi)
    lead = np.pi / 1.618
    x_m = wl.integrate(vdp, traj.x, np.mod(theta_m - traj.x[2], 2 * np.pi) / 1.618,
                       p=free_p).x
    section, _ = wl.stroboscopic_samples(vdp, x_m, T, 3000, p=free_p, phase="theta")
    rel = []
    for delta in (1e-3, 1e-5):
        wall = {"sigma": gp.value - delta}
        dmap = wl.ImpactDiscontinuityMapping(vdp, "impact", gp.state, p=wall)
        cmap = wl.CorrectedMap(vdp, dmap, period=T, lead=lead, free=["x", "v"],
                               reference={"theta": theta_m}, p=free_p)
        evs = [cmap.evaluate(z[:2]) for z in section]
        k = int(np.argmax([ev.extra["impact_speed"] for ev in evs]))
        assert evs[k].extra["impact_speed"] > 0.5 * np.sqrt(2 * dmap.acceleration * delta)
        true = wl.integrate(vdp, section[k], T, p=wall, **TIGHT)
        assert len(true.events.of("impact")) == 1
        speed = true.events.x_before[true.events.of("impact")[0], 1]
        assert abs(speed - evs[k].extra["impact_speed"]) < 0.05 * speed
        free_img = wl.integrate(vdp, section[k], T, p=free_p, **TIGHT).x[:2]
        rel.append(np.linalg.norm(evs[k].image - true.x[:2])
                   / np.linalg.norm(true.x[:2] - free_img))
    assert rel[0] < 0.1 and rel[1] < 0.3 * rel[0]          # relative error ~ sqrt(delta)


def test_square_root_map_fixed_point_and_exponents():
    before = wl.square_root_map_scan(0.5, [-1e-3, -1e-2], iterations=500, transient=200)
    assert np.allclose(before.points[:, -1], np.array([-1e-3, -1e-2]) / 0.5, rtol=1e-9)
    assert np.allclose(before.lyapunov, np.log(0.5), atol=1e-12)
    assert np.all(before.impact_fraction == 0)
    mu = np.geomspace(1e-5, 1e-2, 12)
    robust = wl.square_root_map_scan(0.8, mu, iterations=5000)
    assert np.all(robust.lyapunov > 0.05)                   # chaos for 2/3 < lambda < 1
    small = wl.square_root_map_scan(0.1, mu, iterations=5000)
    assert np.all(small.lyapunov < -0.05)                   # periodic for small lambda
    # the scan agrees with the generic map tools on the DiscreteMap form
    fmap = wl.square_root_map(0.8, 1e-3)
    spec = wl.lyapunov_spectrum_map(fmap, [-1e-3], iterations=5000, transient=2000)
    one = wl.square_root_map_scan(0.8, [1e-3], iterations=5000, transient=2000)
    assert abs(spec.exponents[0] - one.lyapunov[0]) < 1e-10
    with pytest.raises(ModelError):
        wl.square_root_map(1.2)


def test_circle_map_rotation_and_exponent():
    cm = wl.GrazingCircleMap(rho=0.6180339887498949, psi_g=0.3, c=8.0, kappa=0.3)
    zero = cm.scan([0.0], iterations=2000)
    assert abs(zero["rotation"][0] - cm.rho) < 1e-12 and zero["lyapunov"][0] == 0.0
    assert np.all(cm.kick([0.3, 0.3 + 0.1], 1e-4) == [0.3 * 1e-2, 0.0])
    # the generic map tools (finite-difference Jacobian) agree with the scan's exponent
    fmap = cm.as_map(1e-3)
    spec = wl.lyapunov_spectrum_map(fmap, [0.05], iterations=3000)
    one = cm.scan([1e-3], iterations=3000, transient=0, psi0=0.05)
    assert abs(spec.exponents[0] - one["lyapunov"][0]) < 1e-4
    with pytest.raises(ModelError):
        cm.scan([-1e-3])


def test_correction_order_fits_a_known_power_law_and_sets_vanishing_corrections_apart():
    from walkerlab.analysis.grazing import correction_order
    d = np.logspace(-8, -6, 5)
    order = correction_order(d, 2.0 * d ** 1.5)
    assert abs(order.exponent - 1.5) < 1e-12 and order.vanishing == []
    assert order.exponent_with_correction == order.exponent
    # the smallest offset's correction is rounding (the image is the smooth map's)
    c = 2.0 * d ** 0.5
    c[0] = 1e-20
    order = correction_order(d, c)
    assert order.vanishing == [d[0]] and abs(order.exponent_with_correction - 0.5) < 1e-12
    assert order.exponent > 1                            # the vanishing point drags the full fit
    with pytest.raises(wl.ModelError, match="at least two points"):
        correction_order([1e-6], [1e-3])
    with pytest.raises(wl.ModelError, match="finite and positive"):
        correction_order([1e-6, 1e-5], [-1.0, 1e-3])
