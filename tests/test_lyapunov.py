"""Lyapunov spectra: an analytic map exponent, and a hybrid flow whose exponents follow from
its Floquet multipliers (saltation matrices at the impacts)."""

import numpy as np

import walkerlab as wl
from walkerlab.models import impact_map_jacobian


def test_logistic_map_at_r4_has_exponent_ln2():
    logistic = wl.DiscreteMap(lambda z, p: p[0] * z * (1 - z), 1, {"r": 4.0},
                              jacobian=lambda z, p: np.array([[p[0] * (1 - 2 * z[0])]]))
    spec = wl.lyapunov_spectrum_map(logistic, [0.3], iterations=20000, transient=100)
    assert abs(spec.exponents[0] - np.log(2.0)) < 1e-2
    assert spec.per == "iterate"


def test_hybrid_flow_exponents_equal_log_multipliers_over_period(ball, ball_orbits):
    x = ball_orbits[0]                                     # the stable period-1 motion
    T = 2.0 / 3.0
    spec = wl.lyapunov_spectrum(ball, x + np.array([0.0, 1e-4, 0.0]), interval=T,
                                duration=600 * T, transient=20 * T)
    mu = np.linalg.eigvals(impact_map_jacobian(x[2], 0.12, 3 * np.pi, 0.5))
    expected = np.log(np.abs(mu)) / T                      # a complex pair: equal moduli
    assert abs(spec.exponents[0]) < 1e-9                   # the flow direction
    assert abs(spec.exponents[1:].sum() - expected.sum()) < 1e-6
    assert np.max(np.abs(spec.exponents[1:] - expected)) < 0.01
    # without saltation the result would be the free-flight one (all zero): the check bites
    assert expected.max() < -1.0


def test_spread_is_in_the_order_of_the_exponents():
    # running estimates of two exponents whose columns come out of the QR steps in increasing
    # order; the second converges (spread 0), the first keeps wandering (spread 0.2)
    history = np.array([[-1.0, 0.5], [-1.2, 0.5], [-1.1, 0.5], [-1.0, 0.5]])
    spec = wl.LyapunovSpectrum(np.sort(history[-1])[::-1], history, np.arange(4.0),
                               np.zeros(1), None, "iterate")
    assert spec.exponents.tolist() == [0.5, -1.0]
    assert np.allclose(spec.spread(last_fraction=1.0), [0.0, 0.2])
