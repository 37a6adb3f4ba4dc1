"""Centre-manifold reduction by the finite differences of thesis appendix B: the stencils
against closed-form derivatives, the thesis' Example 2, maps built with a known invariant
manifold and reduced map (parameter-dependent unfoldings, a non-orthogonal splitting, a
rotated frame, a two-dimensional centre) and the typed errors."""

import math

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.analysis.normal_forms import (centre_manifold, monomials, observed_order,
                                             taylor_coefficients)


def test_monomials_are_complete_and_ordered():
    assert monomials(2, 2) == [(2, 0), (1, 1), (0, 2)]
    assert len(monomials(3, 3)) == 10
    assert all(sum(e) == 3 for e in monomials(3, 3))


def _smooth(v):
    x, y = v
    return np.array([np.exp(x) * np.sin(2 * y) + x ** 3, np.cos(x + y)])


def _exact(alpha):
    """Closed-form derivatives of _smooth at 0."""
    a, b = alpha
    # d^a/dx^a exp(x) = 1; d^b/dy^b sin(2y) at 0 = 2^b sin(b pi/2)
    first = 2.0 ** b * math.sin(b * math.pi / 2) + (6.0 if alpha == (3, 0) else 0.0)
    second = math.cos((a + b) * math.pi / 2)
    return np.array([first, second])


@pytest.mark.parametrize("degree", [1, 2, 3])
def test_taylor_coefficients_match_closed_forms_with_honest_error_estimates(degree):
    tc = taylor_coefficients(_smooth, 2, degree, [0.2, 0.2], levels=4)
    for j, alpha in enumerate(tc.monomials):
        exact = _exact(alpha) / float(np.prod([math.factorial(a) for a in alpha]))
        err = np.abs(tc.values[:, j] - exact)
        assert np.all(err < 1e-7), (alpha, err)
        assert np.all(err <= 10 * tc.errors[:, j] + 1e-10), (alpha, err, tc.errors[:, j])


def test_richardson_extrapolation_beats_plain_central_differences():
    plain = taylor_coefficients(_smooth, 2, 3, [0.05, 0.05], levels=1)
    rich = taylor_coefficients(_smooth, 2, 3, [0.2, 0.2], levels=4)
    for j, alpha in enumerate(plain.monomials):
        exact = _exact(alpha) / float(np.prod([math.factorial(a) for a in alpha]))
        e_plain = np.max(np.abs(plain.values[:, j] - exact))
        e_rich = np.max(np.abs(rich.values[:, j] - exact))
        assert e_rich < e_plain / 100 or e_plain < 1e-9, (alpha, e_plain, e_rich)
    # second-order convergence of the plain stencils: halving h divides the error by ~4
    tab = rich.tables[rich.monomials.index((2, 1))]
    exact = _exact((2, 1))
    e = [np.max(np.abs(tab[i, 0] - exact)) for i in range(3)]
    assert 3.5 < e[0] / e[1] < 4.5 and 3.5 < e[1] / e[2] < 4.5


example2 = wl.models.thesis_example2


@pytest.mark.parametrize("mu", [0.2, 0.5, 0.8])
def test_thesis_example_2_centre_manifold_and_reduced_map(mu):
    cm = centre_manifold(example2(mu), [0.0, 0.0], order=3, steps=[0.1], levels=3)
    assert np.allclose(cm.centre_multipliers, [1.0])
    assert np.allclose(cm.V_c[:, 0], [1.0, 0.0])
    # reduced map x' = x + x^3/(mu - 1) + O(x^4)
    assert abs(cm.coefficient((1,))[0] - 1.0) < 1e-10
    assert abs(cm.coefficient((2,))[0]) < 1e-10
    assert abs(cm.coefficient((3,))[0] - 1.0 / (mu - 1.0)) < 1e-8
    # centre manifold y = x^2/(mu - 1) + 0 x^3 + O(x^4)
    assert abs(cm.manifold[(2,)][1] - 1.0 / (mu - 1.0)) < 1e-8
    assert abs(cm.manifold[(3,)][1]) < 1e-8
    assert np.allclose(cm.manifold_point([0.1]), [0.1, 0.01 / (mu - 1.0)], atol=1e-9)


A_CUBIC, KAPPA, LAM_H = 0.3, 0.7, 0.4


def g_true(u, e1, e2):
    """A two-parameter unfolding: fold (e1) and multiplier shift (e2), non-polynomial."""
    return u + e1 + e2 * u + np.sin(u) - u - u ** 2 + A_CUBIC * u ** 3


def phi_true(u, e1, e2):
    """The invariant manifold w = phi(u, mu) (tangent at the origin, moves with e1)."""
    return 0.5 * e1 + 2 * (1 - np.cos(u)) + u * e2 + 0.5 * u ** 3 - 0.3 * e1 * u


def constructed_map(kappa=KAPPA, Q=None):
    """u' = g + kappa (w - phi), w' = LAM_H (w - phi) + phi(u'): w = phi is invariant and
    carries u' = g; in the frame z = Q (u, w)."""
    Q = np.eye(2) if Q is None else Q

    def step(z, p):
        u, w = Q.T @ z
        e1, e2 = p
        u1 = g_true(u, e1, e2) + kappa * (w - phi_true(u, e1, e2))
        w1 = LAM_H * (w - phi_true(u, e1, e2)) + phi_true(u1, e1, e2)
        return Q @ np.array([u1, w1])
    return wl.DiscreteMap(step, 2, {"e1": 0.0, "e2": 0.0}, name="constructed")


def test_known_manifold_and_reduced_map_with_two_unfolding_parameters():
    cm = centre_manifold(constructed_map(kappa=0.0), [0.0, 0.0], ["e1", "e2"], order=3,
                         steps=[0.1, 0.1, 0.1], levels=4)
    g = {(1, 0, 0): 1.0, (0, 1, 0): 1.0, (1, 0, 1): 1.0, (2, 0, 0): -1.0,
         (3, 0, 0): A_CUBIC - 1.0 / 6.0}
    for e in monomials(3, 1) + monomials(3, 2) + monomials(3, 3):
        val, err = cm.coefficient(e, error=True)
        assert abs(val[0] - g.get(e, 0.0)) < 1e-7, (e, val)
        assert err[0] < 1e-6
    h = {(0, 1, 0): 0.5, (2, 0, 0): 1.0, (1, 0, 1): 1.0, (3, 0, 0): 0.5, (1, 1, 0): -0.3}
    for e, c in cm.manifold.items():
        assert abs(c[1] - h.get(e, 0.0)) < 1e-7 and abs(c[0]) < 1e-12, (e, c)
    # predicted multiplier of the reduced map: g_u + g_{u e2} e2 (exact to this order)
    assert abs(cm.reduced_jacobian([0.0], [0.0, 0.02])[0, 0] - 1.02) < 1e-7


def test_fixed_points_of_the_reduced_map_match_newton_on_the_full_map():
    fmap = constructed_map()
    cm = centre_manifold(fmap, [0.0, 0.0], ["e1", "e2"], order=3, steps=[0.1, 0.1, 0.1])
    errors = []
    for e1 in (1e-3, 2.5e-4):                        # two fixed points near u = +-sqrt(e1)
        pred = cm.fixed_points([e1, 0.0])
        pred = pred[np.abs(pred) < 0.2]
        assert pred.size == 2 and pred[0] < 0 < pred[1]
        err = 0.0
        for u in pred:
            z = cm.manifold_point([u], [e1, 0.0])
            orbit = wl.find_periodic_orbit(fmap, z, {"e1": e1}, tol=1e-14)
            err = max(err, np.max(np.abs(orbit.z - z)))
            lam = cm.reduced_jacobian([u], [e1, 0.0])[0, 0]
            slow = orbit.multipliers[np.argmin(np.abs(orbit.multipliers - 1))]
            assert abs(lam - slow) < 10 * abs(u) ** 3, (u, lam, slow)
            assert np.sign(lam - 1) == -np.sign(u)       # the fold's stable and unstable sides
        errors.append(err)
    # a degree-3 reduction misses O(u^4) in g; near the fold the fixed point moves by O(u^3)
    assert errors[0] < 10 * 1e-3 ** 1.5 and errors[0] / errors[1] > 5, errors


def test_invariance_in_a_rotated_frame_with_a_skew_splitting():
    th = 0.6
    Q = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    fmap = constructed_map(kappa=KAPPA, Q=Q)
    cm = centre_manifold(fmap, [0.0, 0.0], ["e1", "e2"], order=3, steps=[0.1, 0.1, 0.1])
    assert abs(cm.centre_multipliers[0] - 1.0) < 1e-8       # Jacobian by differences
    manifold_err, step_err = [], []
    for s in (0.04, 0.02):
        mu = np.array([2e-3, -1e-2]) * (s / 0.04) ** 2     # parameters scale like u^2
        m_err = i_err = 0.0
        for u in (s, -s):
            z = cm.manifold_point([u], mu)
            uu, ww = Q.T @ z
            m_err = max(m_err, abs(ww - phi_true(uu, *mu)))  # on w = phi(u, mu)
            pred = cm.manifold_point(cm.reduced_map([u], mu), mu)
            i_err = max(i_err, np.max(np.abs(fmap(z, mu) - pred)))   # invariance
        manifold_err.append(m_err)
        step_err.append(i_err)
    # both are truncation errors of degree 4: halving the amplitude divides them by ~16
    for e in (manifold_err, step_err):
        assert e[0] < 5e-5 and e[0] / e[1] > 10, e


def test_two_dimensional_centre_of_two_uncoupled_example_2_maps():
    def step(z, p):
        x1, y1, x2, y2 = z
        return np.array([x1 + x1 * y1, 0.5 * y1 - x1 ** 2, x2 + x2 * y2, 0.2 * y2 - x2 ** 2])
    cm = centre_manifold(wl.DiscreteMap(step, 4, {}), np.zeros(4), order=3, steps=[0.1, 0.1],
                         normalize=[0, 2])
    assert cm.n_centre == 2
    assert np.allclose(cm.reduced[(3, 0)], [1 / (0.5 - 1), 0.0], atol=1e-8)
    assert np.allclose(cm.reduced[(0, 3)], [0.0, 1 / (0.2 - 1)], atol=1e-8)
    assert np.allclose(cm.reduced[(2, 1)], 0.0, atol=1e-8)
    assert np.allclose(cm.manifold[(2, 0)], [0, 1 / (0.5 - 1), 0, 0], atol=1e-8)


def test_round_trip_through_json_data():
    cm = centre_manifold(example2(0.5), [0.0, 0.0], order=3, steps=[0.1])
    back = wl.CentreManifold.from_dict(cm.as_dict())
    assert back.reduced.keys() == cm.reduced.keys()
    assert np.allclose(back.reduced_map([0.1]), cm.reduced_map([0.1]))
    assert np.allclose(back.manifold_point([0.1]), cm.manifold_point([0.1]))


def test_typed_errors_tell_what_to_change():
    with pytest.raises(wl.ModelError, match="not a fixed point"):
        centre_manifold(example2(0.5), [0.1, 0.0])
    hyperbolic = wl.DiscreteMap(lambda z, p: 0.5 * z, 2, {})
    with pytest.raises(wl.ModelError, match="centre=<count>"):
        centre_manifold(hyperbolic, [0.0, 0.0])
    resonant = wl.DiscreteMap(lambda z, p: np.array([0.9 * z[0], 0.81 * z[1] + z[0] ** 2]),
                              2, {})
    with pytest.raises(wl.ModelError, match="resonance"):
        centre_manifold(resonant, [0.0, 0.0], centre=1, order=2)
    with pytest.raises(wl.ModelError, match="steps needs"):
        centre_manifold(example2(0.5), [0.0, 0.0], steps=[0.1, 0.1])
    with pytest.raises(wl.ModelError, match="order"):
        centre_manifold(example2(0.5), [0.0, 0.0], order=4)


def test_reduced_cubic_coefficient_is_invariant_under_a_nonlinear_change_of_coordinates():
    mu = 0.5
    cm = centre_manifold(wl.models.conjugated_example2(mu), [0.0, 0.0], order=3, steps=[0.1], levels=4,
                         normalize=0)
    assert abs(cm.coefficient((2,))[0]) < 1e-8
    assert abs(cm.coefficient((3,))[0] - 1.0 / (mu - 1.0)) < 1e-7
    # the plain estimates converge at order 2 (a non-polynomial composite map)
    tab = cm.tableau((3,))
    raw = np.abs(tab[:, 0, 0] - 1.0 / (mu - 1.0))
    assert raw[0] > raw[1] > raw[2] > raw[3] and raw[0] > 1e-4
    fine = centre_manifold(wl.models.conjugated_example2(mu), [0.0, 0.0], order=3, steps=[0.01],
                           levels=4, normalize=0)
    assert abs(observed_order(fine.tableau((3,)))[-1] - 2) < 0.2      # asymptotic regime
    with pytest.raises(wl.ModelError, match="from_dict"):
        wl.CentreManifold.from_dict(cm.as_dict()).tableau((3,))


def test_observed_order_is_two_for_smooth_maps_and_negative_for_a_corner():
    tc = taylor_coefficients(_smooth, 2, 3, [0.2, 0.2], levels=4)
    orders = observed_order(tc.tables[tc.monomials.index((2, 1))])
    assert np.all(np.abs(orders - 2) < 0.2), orders
    # an odd function with a u|u| term (two events coinciding at the origin): order -1
    corner = taylor_coefficients(lambda v: np.array([v[0] + 0.1 * v[0] * abs(v[0]) + v[0] ** 3]),
                                 1, 3, [0.1], levels=4)
    orders = observed_order(corner.tables[0])
    assert np.all(np.abs(orders + 1) < 0.05), orders


def test_poincare_map_of_a_hybrid_flow_at_a_flip_unfolded_in_the_slope(garcia, garcia_orbit):
    """The simplest walker's period doubling (thesis-independent, Garcia et al. 1998): the
    reduction of its Poincaré map in the slope predicts how the multiplier of the moving
    fixed point leaves -1, checked against Newton shooting with variational Jacobians."""
    pmap = wl.PoincareMap(garcia, "heelstrike")
    branch = wl.continuation(pmap, garcia_orbit, "gamma", wl.PseudoArclength(ds=2e-3, ds_max=5e-3),
                             wl.ContinuationSettings(bounds=(0.0, 0.0175), progress=False))
    flip = branch.of_kind("flip")[0]
    gam = flip.parameter
    orbit = wl.find_periodic_orbit(pmap, flip.point.orbit.z, {"gamma": gam})
    cm = centre_manifold(pmap, orbit.z, ["gamma"], p={"gamma": gam}, centre=1, order=3,
                         steps=[0.01, 1e-4], levels=3)
    assert abs(cm.centre_multipliers[0] + 1) < 1e-6
    for e in ((1, 0), (0, 1), (1, 1), (2, 0)):          # smooth: plain stencils at order 2
        assert abs(observed_order(cm.tableau(e))[0] - 2) < 0.1, e
    for d in (1e-4, -1e-4):
        u = cm.fixed_points([d])
        u = u[np.argmin(np.abs(u))]
        newton = wl.find_periodic_orbit(pmap, orbit.z, {"gamma": gam + d})
        slow = newton.multipliers[np.argmin(np.abs(newton.multipliers + 1))].real
        pred = cm.reduced_jacobian([u], [d])[0, 0]
        assert abs(pred - slow) < 0.02 * abs(slow + 1), (d, pred, slow)
        assert np.max(np.abs(cm.manifold_point([u], [d]) - newton.z)) < 1e-6


#: a non-orthogonal linear change of coordinates (its inverse is computed once)
SHEAR = np.array([[1.0, 0.4, 0.0], [0.1, 0.8, 0.2], [0.0, 0.3, 1.2]])


def _conjugated_neimark_sacker_map(theta, d0, L=np.eye(3)):
    """``Φ ∘ M ∘ Φ⁻¹`` with ``M`` the normal form ``w ↦ e^{iθ} w (1 + d0 |w|²)`` (``w = x1 +
    i x2``) beside a contraction ``x3 ↦ 0.4 x3``, and ``Φ(x) = L x + Q(x)`` a change of
    coordinates with a quadratic part that mixes all three (``Φ⁻¹`` by fixed-point
    iteration). Its centre manifold is curved and its Taylor coefficients are not those of a
    normal form, but ``d`` is invariant up to the eigenvector's scale: in ``x`` the unit
    eigenvector ``v0 = (1, −i, 0)/√2`` gives ``w = √2 z``, so ``d = 2 d0``; in the new
    coordinates the unit eigenvector is ``L v0 / |L v0|``, so ``d = 2 d0 / |L v0|²``."""
    rot = np.exp(1j * theta)
    L_inv = np.linalg.inv(L)

    def Q(x):
        x1, x2, x3 = x
        return np.array([0.3 * x1 * x2 - 0.2 * x3 ** 2 + 0.5 * x1 * x3,
                         0.4 * x1 ** 2 + 0.7 * x2 * x3 - 0.1 * x2 ** 2,
                         0.6 * x1 ** 2 - 0.3 * x1 * x2 + 0.2 * x2 ** 2])

    def step(y, p):
        y = np.asarray(y, dtype=float)
        x = L_inv @ y
        for _ in range(60):                  # Φ⁻¹(y): x = L⁻¹(y − Q(x)), a contraction near 0
            x = L_inv @ (y - Q(x))
        w = complex(x[0], x[1])
        w = rot * w * (1.0 + d0 * abs(w) ** 2)
        m = np.array([w.real, w.imag, 0.4 * x[2]])
        return L @ m + Q(m)
    return wl.DiscreteMap(step, 3, {})


@pytest.mark.parametrize("d0, L", [(-0.7 + 0.2j, np.eye(3)), (0.45 - 0.3j, np.eye(3)),
                                   (-0.7 + 0.2j, SHEAR)])
def test_the_neimark_sacker_coefficient_is_that_of_the_normal_form_after_a_change_of_coordinates(d0, L):
    cm = centre_manifold(_conjugated_neimark_sacker_map(1.1, d0, L), np.zeros(3), order=3,
                         centre=2, steps=[0.02, 0.02])
    assert cm.manifold                                 # the centre manifold is curved
    d, err = cm.neimark_sacker_coefficient(error=True)
    expected = 2 * d0 / np.linalg.norm(L @ np.array([1, -1j, 0]) / np.sqrt(2)) ** 2
    assert abs(d - expected) < 1e-5 * abs(expected) and err < 1e-4
    # sub- against supercritical is the sign of Re d
    assert np.sign(d.real) == np.sign(d0.real)


def test_the_neimark_sacker_coefficient_needs_a_complex_pair_to_order_3():
    with pytest.raises(wl.ModelError, match="complex pair"):
        centre_manifold(example2(0.5), [0.0, 0.0], order=3,
                        steps=[0.1]).neimark_sacker_coefficient()
    low = centre_manifold(_conjugated_neimark_sacker_map(1.1, -0.5), np.zeros(3), order=2,
                          centre=2, steps=[0.02, 0.02])
    with pytest.raises(wl.ModelError, match="order=3"):
        low.neimark_sacker_coefficient()
