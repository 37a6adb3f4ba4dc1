"""The shared type checks of user-given scalars (walkerlab.validation)."""

import numpy as np
import pytest

from walkerlab.validation import is_count, is_real


@pytest.mark.parametrize("value, count", [
    (1, True), (np.int64(3), True), (10**20, True),
    (0, False), (-2, False), (True, False), (False, False), (2.0, False), (np.float64(2), False),
    ("3", False), (None, False),
])
def test_a_count_is_an_integer_of_at_least_one_and_not_a_bool(value, count):
    assert is_count(value) is count


@pytest.mark.parametrize("value, real", [
    (1, True), (1.5, True), (np.float32(2), True), (np.int8(-1), True), (np.inf, True),
    (np.nan, True), (True, False), ("1", False), (None, False), (1j, False),
    (np.array([1.0]), False),
])
def test_a_real_number_is_an_int_or_float_and_not_a_bool(value, real):
    assert is_real(value) is real
