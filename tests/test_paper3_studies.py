"""The paper-3 studies stored in data/cache: one point of the post-grazing sweep is recomputed
here and matches: bit for bit what the integrator computes, to 1e-12 what numpy and LAPACK
compute from it. (That every study is stored for the current code is checked in
test_studies.py.)"""

import numpy as np
import pytest

from walkerbook.studies import ch03_quasiperiodic as paper3


@pytest.fixture(scope="module")
def setup():
    return paper3.grazing_setup()


def test_setup_reproduces_the_probe(setup):
    assert abs(setup.rho - 0.6165832) < 1e-6
    assert abs(setup.sigma_g - 2.161) < 1e-3
    # the two grazing estimates agree: apex fit and clearance along the section curve
    dmap = setup.dmap(0.0)
    assert abs(dmap.h_min(setup.grazing_curve.state(setup.circle_map.psi_g)[0])) < 1e-8


def test_one_point_of_the_post_grazing_sweep_is_recomputed(setup):
    stored = next(r for r in paper3.run("paper3-post-grazing")["rows"] if r["delta"] == 1e-4)
    fresh = paper3.post_grazing_attractor(1e-4, setup=setup)
    # the simulation itself is bit-identical on any machine ...
    for key in ("rho", "impacts_per_period", "max_impact_speed", "points"):
        assert np.array_equal(np.asarray(fresh[key]), np.asarray(stored[key])), key
    # ... but the curve fit, the phases and the QR steps of the Lyapunov spectrum go through
    # numpy's and LAPACK's CPU-specific kernels, which differ in the last bits between
    # processors (seen: 4e-16 in d_max, stored on one x86-64 machine, recomputed on another)
    for key in ("d_max", "d_mean", "psi", "lyapunov"):
        np.testing.assert_allclose(fresh[key], stored[key], rtol=1e-12, atol=1e-15, err_msg=key)
