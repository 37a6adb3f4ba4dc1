"""walkerlab.analysis.fits: rates and lines on sequences whose answer is known, and their errors."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.analysis import fits
from walkerlab.errors import ModelError


# --- rates of settling, straight lines (chapters 4-6) ----------------------------------------

def test_exported_from_the_package():
    for name in ("LineFit", "contraction_rate", "linear_fit", "settling_rate"):
        assert getattr(wl, name) is getattr(wl.analysis, name) is getattr(fits, name)


def test_contraction_rate_of_a_geometric_sequence():
    d = 0.02 * 0.3 ** np.arange(25)
    assert fits.contraction_rate(d, 8, 12) == pytest.approx(0.3, rel=1e-12)
    growth = 1e-4 * 1.3 ** np.arange(25)
    assert fits.contraction_rate(growth, 16, 20) == pytest.approx(1.3, rel=1e-12)


def test_contraction_rate_uses_only_its_window():
    d = np.r_[[5.0, 0.0, -1.0], 2.0 * 0.5 ** np.arange(5), [np.nan]]   # junk outside 3..7
    assert fits.contraction_rate(d, 3, 7) == pytest.approx(0.5, rel=1e-12)


@pytest.mark.parametrize("first, last", [(4, 4), (5, 2), (-3, 2), (0, 10)])
def test_contraction_rate_refuses_an_empty_or_outside_window(first, last):
    with pytest.raises(ModelError, match="window"):
        fits.contraction_rate(np.ones(10), first, last)


@pytest.mark.parametrize("bad", [0.0, -1e-3, np.nan, np.inf])
def test_contraction_rate_refuses_a_non_positive_end(bad):
    d = np.ones(6)
    d[5] = bad
    with pytest.raises(ModelError, match="positive"):
        fits.contraction_rate(d, 1, 5)


def test_contraction_rate_refuses_a_table():
    with pytest.raises(ModelError, match="one-dimensional"):
        fits.contraction_rate(np.ones((3, 3)), 0, 2)


def test_settling_rate_of_an_exponential_after_its_transient():
    k = np.arange(150)
    d = 3e-2 * 0.85 ** k + 1e-1 * 0.2 ** k      # a fast mode, gone long before step 60
    assert fits.settling_rate(d, start=60) == pytest.approx(0.85, rel=1e-9)
    assert fits.settling_rate(d) < 0.85           # the fast mode biases a fit from step 0


def test_settling_rate_is_the_least_squares_slope_of_the_logarithm():
    rng = np.random.default_rng(3)
    k = np.arange(40)
    d = np.exp(-0.1 * k + rng.normal(0, 0.05, k.size))
    slope = np.polyfit(k[10:], np.log(d[10:]), 1)[0]
    assert fits.settling_rate(d, start=10) == pytest.approx(np.exp(slope), rel=1e-14)


def test_settling_rate_errors():
    with pytest.raises(ModelError, match="at least two"):
        fits.settling_rate([1.0, 0.5, 0.25], start=2)
    with pytest.raises(ModelError, match="positive"):
        fits.settling_rate([1.0, 0.5, 0.0, 0.25])
    with pytest.raises(ModelError, match="start"):
        fits.settling_rate([1.0, 0.5], start=-1)
    with pytest.raises(ModelError, match="one-dimensional"):
        fits.settling_rate([[1.0, 0.5]])


def test_linear_fit_recovers_a_line():
    x = np.linspace(-0.03, 0.03, 11)
    line = fits.linear_fit(x, -4.5 * x + 0.01)
    assert isinstance(line, fits.LineFit)
    assert line.slope == pytest.approx(-4.5, rel=1e-12)
    assert line.intercept == pytest.approx(0.01, abs=1e-14)


def test_linear_fit_errors():
    with pytest.raises(ModelError, match="two points"):
        fits.linear_fit([1.0], [2.0])
    with pytest.raises(ModelError, match="one length"):
        fits.linear_fit([1.0, 2.0], [2.0, 3.0, 4.0])
    with pytest.raises(ModelError, match="undefined"):
        fits.linear_fit([1.0, 1.0, 1.0], [2.0, 3.0, 4.0])
    with pytest.raises(ModelError, match="finite"):
        fits.linear_fit([1.0, np.nan], [2.0, 3.0])
