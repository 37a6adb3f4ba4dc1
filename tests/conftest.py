"""Shared fixtures: the validation models (compiled once per test session)."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.models import bouncing_ball, period_one_orbits, simplest_walker


@pytest.fixture(scope="session")
def garcia():
    return simplest_walker()


@pytest.fixture(scope="session")
def garcia_fd():
    """The simplest walker without derivative kernels (the finite-difference path)."""
    return simplest_walker(analytic_derivatives=False)


@pytest.fixture(scope="session")
def ball():
    return bouncing_ball()


@pytest.fixture(scope="session")
def garcia_orbit(garcia):
    th, dth = wl.models.GARCIA_FIXED_POINT_0009
    z0 = [th, dth, 2 * th, (1 - np.cos(2 * th)) * dth]
    return wl.find_periodic_orbit(wl.PoincareMap(garcia, "heelstrike"), z0)


@pytest.fixture(scope="session")
def ball_orbits():
    return period_one_orbits(0.12, 3 * np.pi, 0.5)
