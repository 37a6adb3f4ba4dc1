"""The paper-6 studies stored in data/cache: the chapter's gaits are what the studies say, and
stored results are recomputed. (That every study is stored for the current code is checked
in test_studies.py.)"""

import inspect

import numpy as np
import pytest

from walkerlab import control as C
from walkerbook.studies import ch05_gait_control as paper6


def test_gait_A_is_highly_unstable_and_its_stored_walk_is_recomputed():
    g = paper6.controlled_gait("A")
    assert g.orbit.n_unstable == 1 and g.orbit.spectral_radius > 2
    stored = paper6.run("paper6-gain-A")
    law = paper6.design(g.lin, limit=paper6.LIMIT)
    z0 = g.orbit.z.copy()
    z0[g.cmap.coordinate_names.index(stored["start"])] += stored["kick"]
    run = C.simulate_control(g.cmap, z0, 5, law)
    np.testing.assert_allclose(run.u, np.asarray(stored["controlled"]["u"])[:5], rtol=1e-9,
                               atol=1e-13)


def test_design_refuses_a_gait_it_has_no_targets_for():
    g = paper6.controlled_gait("A")
    stable = C.ControlLinearisation(np.diag([0.5, 0.2]), np.ones(2), np.zeros(2), np.zeros(2),
                                    0.0, "u", ("a", "b"))
    with pytest.raises(paper6.ModelError, match="0 unstable"):
        paper6.design(stable)
    mu, kappa = g.lin.conditioning(paper6.design(g.lin))
    assert np.all(np.diff(np.abs(mu)) <= 1e-12) and np.all(kappa >= 1.0 - 1e-9)


def test_a_point_of_the_stored_basin_is_recomputed():
    basin = paper6.run("paper6-basin-A")
    conv = np.asarray(basin["converged"])
    r, c = np.argwhere(conv)[-1]
    defaults = {k: v.default for k, v in inspect.signature(paper6.basin_slice).parameters.items()}
    defaults.update(paper6.STUDIES["paper6-basin-A"][1])
    point = paper6._basin_point(defaults["name"], defaults["axis"], list(defaults["axes"]),
                                basin["offsets"][0][c], basin["offsets"][1][r],
                                cycles=defaults["cycles"], tol=defaults["tol"],
                                escape=defaults["escape"])
    assert point["converged"] == 1.0 and point["returns"] == basin["returns"][r][c]
