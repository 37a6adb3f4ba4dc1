"""The walker map of the paper-2 chapter (FootWidthMap) and the paper-2 studies stored in
data/cache: one point of the width scan is recomputed here and matches. (That every study is
stored for the current code is checked in test_studies.py.)"""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.walkers.foot_width import FootWidthMap
from walkerlab.walkers.model import walker_2d
from walkerlab.io import to_jsonable
from walkerbook.studies import ch02_normal_forms as paper2


@pytest.fixture(scope="module")
def half():
    return paper2.gait_map(1.0)


def test_the_2d_gait_is_a_fixed_point_for_every_foot_width(half):
    fmap, z0 = half
    for eps in (0.05, 1.0 / 0.84, 5.0):
        assert np.max(np.abs(fmap(z0, (eps, 0.0)) - z0)) < 1e-8


def test_coordinates_round_trip_and_the_swing_foot_anchors_are_dead(half):
    fmap, z0 = half
    rng = np.random.default_rng(3)
    z = z0 + 1e-3 * rng.standard_normal(z0.size)
    p = (0.5, 0.0)
    x = fmap.full_state(z, p)
    assert np.max(np.abs(fmap.coordinates_of(x, p) - z)) < 1e-14
    # the map ignores the left (swing) foot's anchors: moving them changes nothing beyond
    # the integration's own accuracy (they enter the error norm's scale, so the steps
    # differ: 3e-12 with the walkers' DOP853 at rtol 1e-9, below 1e-12 with Dormand-Prince 5(4))
    other = FootWidthMap(fmap.walker, x + np.where(
        np.isin(np.arange(x.size), [fmap.walker.anchor_index("L", j) + c for j in range(2)
                                    for c in range(2)]), 0.3, 0.0))
    assert np.max(np.abs(other(z, p) - fmap(z, p))) < 1e-10


def test_the_sagittal_reflection_is_a_symmetry_and_the_mirror_flips_the_heading(half):
    fmap, z0 = half
    P = fmap.sagittal_reflection()
    assert np.allclose(P @ P, np.eye(fmap.dim))
    iq5 = fmap.coordinate_names.index("q5")
    z = z0.copy()
    z[iq5] = 0.05
    p = (1.0, 0.0)
    a, b = fmap(P @ z, p), P @ fmap(z, p)
    assert np.max(np.abs(a - b)) < 1e-9
    assert abs(fmap(z, p)[iq5] + 0.05) < 1e-3          # neutral heading, flipped by the mirror


def test_asymmetry_breaks_the_symmetry_and_bad_inputs_raise(half):
    fmap, z0 = half
    assert np.max(np.abs(fmap(z0, (1.0, 0.01)) - z0)) > 1e-6
    with pytest.raises(wl.ModelError, match="singular"):
        fmap(z0, (0.0, 0.0))
    with pytest.raises(wl.ModelError, match="extended 2D walker"):
        FootWidthMap(walker_2d(), np.zeros(walker_2d().n))


def test_lateral_block_jacobian_matches_the_full_jacobian(half):
    fmap, z0 = half
    p = (1.0 / 0.84, 0.0)
    full = fmap.evaluate(z0, p, jacobian=True).jacobian
    _, lateral = paper2.lateral_multipliers(fmap, full)
    block = np.linalg.eigvals(paper2.lateral_jacobian(fmap, z0, p))
    assert np.max(np.abs(np.sort_complex(block) - np.sort_complex(lateral))) < 1e-6


def test_one_point_of_the_width_scan_is_recomputed():
    stored = paper2.run("paper2-widths")
    row = next(r for r in stored["rows"] if r["foot_half_width"] == 0.84)
    fresh = to_jsonable(paper2.width_scan(widths=(0.84,))["rows"][0])
    assert abs(fresh["slow"] - row["slow"]) < 1e-9
    assert np.allclose(fresh["lateral"], row["lateral"], atol=1e-9)


def test_the_sagittal_reflection_maps_the_asymmetry_to_its_opposite():
    stride, z0 = paper2.gait_map(1.0, symmetric=False)
    P = stride.sagittal_reflection()
    z = z0.copy()
    z[stride.coordinate_names.index("q5")] = 0.02
    a = stride(P @ z, (1.0, -0.003))
    b = P @ stride(z, (1.0, 0.003))
    assert np.max(np.abs(a - b)) < 1e-9
    assert np.max(np.abs(stride(z, (1.0, 0.003)) - stride(z, (1.0, -0.003)))) > 1e-7
