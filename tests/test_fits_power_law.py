"""walkerlab.analysis.fits: the power-law fit, on data with a known answer, and its errors."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.analysis.fits import PowerLaw, power_law_fit
from walkerlab.errors import ModelError


def test_power_law_fit_recovers_exponent_and_prefactor():
    x = np.geomspace(1e-8, 1e-5, 7)
    fit = power_law_fit(x, 3.5 * x ** 0.5)
    assert isinstance(fit, PowerLaw)
    assert fit.exponent == pytest.approx(0.5, abs=1e-12)
    assert fit.prefactor == pytest.approx(3.5, rel=1e-10)
    assert fit.rms_log_residual < 1e-12 and fit.points == 7
    assert fit(4e-6) == pytest.approx(3.5 * 2e-3, rel=1e-10)


def test_two_points_give_the_exponent_through_them():
    x, y = [1e-7, 1e-6], [1.61e-4, 7.90e-4]
    fit = power_law_fit(x, y)
    assert fit.exponent == pytest.approx(np.log(y[1] / y[0]) / np.log(x[1] / x[0]), rel=1e-12)
    assert fit.rms_log_residual == pytest.approx(0.0, abs=1e-12)


def test_scatter_shows_in_the_residual_and_the_fit_is_least_squares_in_logs():
    x = np.array([1.0, 2.0, 4.0, 8.0])
    noise = np.array([1.1, 0.9, 1.1, 0.9])
    fit = power_law_fit(x, 2 * x ** -1.5 * noise)
    slope, _ = np.polyfit(np.log(x), np.log(2 * x ** -1.5 * noise), 1)
    assert fit.exponent == pytest.approx(slope, rel=1e-12)
    assert fit.rms_log_residual > 0.05


def test_exported_from_the_package():
    assert wl.power_law_fit is power_law_fit and wl.analysis.PowerLaw is PowerLaw


@pytest.mark.parametrize("x, y, words", [
    ([1.0], [1.0], "at least two points"),
    ([1.0, 2.0], [1.0, 2.0, 3.0], "as many x as y"),
    ([1.0, -2.0], [1.0, 2.0], "finite and positive"),
    ([1.0, 2.0], [0.0, 2.0], "finite and positive"),
    ([1.0, 2.0], [np.nan, 2.0], "finite and positive"),
    ([2.0, 2.0], [1.0, 3.0], "two different x"),
])
def test_bad_input_is_a_model_error(x, y, words):
    with pytest.raises(ModelError, match=words):
        power_law_fit(x, y)
