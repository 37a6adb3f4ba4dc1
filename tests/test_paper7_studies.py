"""The paper-7 studies stored in data/cache: a few of their points are recomputed and match,
and the chapter's muscle walker walks where its parts alone do not. (That every study is
stored for the current code is checked in test_studies.py.)"""

import numpy as np
import pytest

from walkerlab.walkers import musculoskeletal as msk
from walkerlab.walkers import muscles as mus
from walkerbook.studies import ch06_musculoskeletal as paper7


def test_calibrated_muscles_are_not_stretched_along_the_passive_gait():
    ranges = paper7.passive_ranges()
    geo = np.empty(4)
    grids = [np.linspace(*ranges[j], 7) for j in mus.JOINTS]
    for m in paper7.muscles():
        pm = np.array([q.value for q in mus.muscle_parameters([m])])
        for phi in np.array(np.meshgrid(*grids)).reshape(3, -1).T:
            mus.mtu_geometry(pm, np.ascontiguousarray(phi), geo)
            assert geo[0] <= m.l_opt + m.l_slack + 1e-12


def test_muscles_keep_the_articulated_walker_walking():
    assert paper7.strides_walked("muscles", max_strides=3) == 3
    assert paper7.strides_walked("no_muscles", max_strides=3) == 0


def test_points_of_the_stored_slice_are_recomputed():
    basin = paper7.run("paper7-basin")
    for config in ("passive", "muscles", "controlled"):
        grid = np.array(basin["strides"][config])
        for i, j in ((2, 2), (6, 6), (9, 4)):
            assert paper7.strides_walked(config, basin["du7"][i], basin["du9"][j]) == grid[i, j]


def test_a_controlled_walker_that_falls_stops_counting_at_the_fall():
    """From this start the controlled walker falls in its first stride (its ``fall`` event
    fires), and its thighs still pass each other afterwards: that is no stride walked."""
    assert paper7.strides_walked("controlled", 0.0, -1.5) == 0


def test_controlled_configuration_is_the_paper6_foot_turn_on_the_passive_gait():
    cmap, law = paper7.controller()
    lin = cmap.linearise(law.z_ref)
    predicted = lin.multipliers(law)
    assert np.min(np.abs(predicted - paper7.CONTROL_TARGET)) < 1e-9        # the torso mode moved
    assert np.min(np.abs(predicted - lin.open_loop_multipliers[0])) > 1e-3  # and not left behind
    assert law.limit == paper7.paper6.LIMIT
    with pytest.raises(paper7.ModelError, match="stride by stride"):
        paper7.strides_walked("controlled", save_steps=True)


def test_joint_ranges_of_a_passive_trajectory():
    ranges = paper7.passive_ranges()
    assert ranges["ankle"] == (np.pi / 2, np.pi / 2)
    assert ranges["knee"][1] == pytest.approx(np.pi, abs=0.01)        # straight in stance
    assert ranges["hip"][0] < np.pi < ranges["hip"][1]


def test_embedding_keeps_the_toe_points():
    w = paper7.walker("muscles")
    pw = paper7.walker("passive")
    x = paper7.start_state("passive")
    xm = w.from_passive_state(x, pw)
    np.testing.assert_allclose(w.skeleton(xm)["feet_R"][:2, [0, 2]],
                               np.repeat(pw.skeleton(x)["feet_R"][:, [0, 2]], 2, axis=0), atol=1e-12)
    with pytest.raises(Exception):
        w.from_passive_state(x, msk.musculoskeletal_walker("2d"))


def test_full_3d_model_walks_from_the_stable_passive_3d_gait():
    res = paper7.run("paper7-gait-3d")
    assert max(abs(complex(*m)) for m in res["multipliers"]) < 1           # a stable passive gait
    assert res["strides"]["muscles"] == 20 and res["settle"] == 150
    assert res["change"][-1] < 1e-3
    w = paper7.walker_3d_muscles()
    x = np.array(res["x_settled"])
    tr = paper7.integrate(w, x, 8.0, s0=w.consistent_discrete(x), terminal={"fall": 1, "left_swing": 2},
                          raise_on_failure=False, **paper7.INTEGRATOR)
    assert tr.occurrences["left_swing"] == 2
    free = w.section_coordinates()
    assert np.max(np.abs(tr.x[free] - x[free])) < 1e-2


def test_unstable_comparison_is_on_paper6_gait_c_with_its_designed_law():
    setup = paper7.unstable_setup()
    lin = setup.gait.lin
    assert np.max(np.abs(lin.open_loop_multipliers)) > 2                   # unstable
    assert np.max(np.abs(lin.multipliers(setup.law))) < 1                  # the law stabilises it
    assert setup.law.limit == paper7.paper6.LIMIT
    mw = setup.muscle_walker
    assert mw.default_parameters()[mw.parameter_index("gamma")] == setup.gait.parameters["gamma"]
    with pytest.raises(KeyError, match="choose from"):
        paper7.unstable_strides("no_muscles")


def test_points_of_the_stored_unstable_slice_are_recomputed():
    res = paper7.run("paper7-unstable")
    for config in paper7.UNSTABLE_CONFIGS:
        grid = np.array(res["strides"][config])
        for i, j in ((5, 5), (4, 7)):
            assert paper7.unstable_strides(config, res["du7"][i], res["du9"][j]) == grid[i, j]
    # the control walks from the gait itself and from a small kick that the passive walker falls from
    assert paper7.unstable_strides("controlled", 0.0, 0.005) == paper7.UNSTABLE_STRIDES
    assert paper7.unstable_strides("passive", 0.0, 0.005) < paper7.UNSTABLE_STRIDES


def test_one_slope_of_the_stored_slope_scan_is_recomputed():
    res = paper7.run("paper7-slope-range")
    k = int(np.argmin(np.abs(np.array(res["slopes"]) - 0.06)))
    fresh = paper7.slope_range(slopes=(res["slopes"][k],))
    for config in ("passive", "muscles"):
        assert fresh["strides"][config][0] == res["strides"][config][k]


def test_the_stored_muscle_variants_are_recomputed_with_how_each_walk_ended():
    stored = paper7.run("paper7-muscle-variants")
    fresh = paper7.muscle_variants()
    assert set(fresh) == set(paper7.MUSCLE_VARIANTS)
    for name, row in fresh.items():
        assert row["strides"] == stored[name]["strides"] and row["end"] == stored[name]["end"]
        assert row["end"] in ("fall", "collapse") and abs(row["end_time"] - stored[name]["end_time"]) < 1e-6
