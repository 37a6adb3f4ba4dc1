"""walkerlab.analysis.fits: power-law fits and closest rationals on data with known answers."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.analysis import fits
from walkerlab.errors import ModelError


def test_power_law_fit_recovers_exponent_and_prefactor():
    x = np.geomspace(1e-6, 1e-2, 9)
    fit = wl.power_law_fit(x, 0.62 * x ** 0.994)
    assert fit.exponent == pytest.approx(0.994, abs=1e-12)
    assert fit.prefactor == pytest.approx(0.62, rel=1e-10)
    assert fit.points == 9
    assert fit(1e-3) == pytest.approx(0.62 * 1e-3 ** 0.994, rel=1e-10)


def test_power_law_fit_is_least_squares_in_log_log():
    # y = x^2 with a relative error of +-10 % alternating: the symmetric log noise cancels
    # at both ends, the slope stays 2 and the prefactor moves by the mean log factor
    x = np.array([1.0, 2.0, 4.0, 8.0])
    y = x ** 2 * np.array([1.1, 1 / 1.1, 1 / 1.1, 1.1])
    fit = wl.power_law_fit(x, y)
    assert fit.exponent == pytest.approx(2.0, abs=1e-12)
    assert fit.prefactor == pytest.approx(1.0, abs=1e-12)


def test_power_law_fit_of_a_decreasing_law():
    h = np.logspace(-3, -1, 7)
    assert wl.power_law_fit(h, 3e-4 / h).exponent == pytest.approx(-1.0, abs=1e-12)


@pytest.mark.parametrize("x, y, match", [
    ([1.0], [1.0], "at least two points"),
    ([1.0, 2.0], [1.0, 2.0, 3.0], "as many x as y"),
    ([1.0, 2.0], [1.0, 0.0], "finite and positive"),
    ([1.0, -2.0], [1.0, 2.0], "finite and positive"),
    ([1.0, 2.0], [1.0, np.nan], "finite and positive"),
    ([2.0, 2.0], [1.0, 3.0], "two distinct x"),
])
def test_power_law_fit_refuses_bad_input(x, y, match):
    with pytest.raises(ModelError, match=match):
        wl.power_law_fit(x, y)


def test_closest_rational_finds_a_known_fraction():
    r = wl.closest_rational(355 / 113 + 1e-12, 200)
    assert (r.p, r.q) == (355, 113)
    assert r.gap == pytest.approx(1e-12, rel=1e-3)


def test_closest_rational_of_the_golden_mean_is_a_fibonacci_ratio():
    golden = (np.sqrt(5) - 1) / 2
    r = wl.closest_rational(golden, 1000)
    assert (r.p, r.q) == (610, 987)
    assert r.gap == pytest.approx(abs(golden - 610 / 987))
    # badly approximable: q^2 |x - p/q| stays near 1/sqrt(5) for the convergents
    assert 0.3 < r.badness < 0.5


def test_closest_rational_of_an_integer():
    r = fits.closest_rational(3.0, 10)
    assert (r.p, r.q, r.gap, r.badness) == (3, 1, 0.0, 0.0)


@pytest.mark.parametrize("x, qmax", [(np.nan, 10), (np.inf, 10), (0.5, 0), (0.5, 2.5),
                                     (0.5, True)])
def test_closest_rational_refuses_bad_input(x, qmax):
    with pytest.raises(ModelError):
        wl.closest_rational(x, qmax)
