"""The paper-3 studies stored in data/cache: one point of the post-grazing sweep is recomputed
here and matches bit for bit. (That every study is stored for the current code is checked in
test_studies.py.)"""

import numpy as np
import pytest

from walkerlab.studies import paper3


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
    for key in ("rho", "d_max", "impacts_per_period", "max_impact_speed"):
        assert fresh[key] == stored[key], key
    assert np.array_equal(np.asarray(fresh["lyapunov"]), np.asarray(stored["lyapunov"]))
