"""Swing-foot clearance: symmetric gaits swing both feet alike; the minimum is resolved
beyond the sampling; kneeless models are refused."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.gait_measures import swing_clearance
from walkerlab.gaits import load_gait


@pytest.fixture(scope="module")
def symmetric():
    rec = load_gait("2d_symmetric")
    return rec.walker(), np.array(rec.x), 2 * rec.period


def test_symmetric_gait_swings_both_feet_alike(symmetric):
    w, x, T = symmetric
    c = swing_clearance(w, x, 1.6 * T)
    assert len(c["L"]) == 1 and len(c["R"]) == 1
    left, right = c["L"][0], c["R"][0]
    assert not left["scuffed"] and 0.002 < left["clearance"] < 0.05
    assert abs(left["clearance"] - right["clearance"]) < 1e-8         # mirror symmetry
    assert abs((left["t_min"] - right["t_min"]) - T / 2) < 1e-3       # half a stride apart
    assert left["t_liftoff"] < left["t_min"] < left["t_knee_lock"] < left["t_touchdown"]
    assert c["min"] == min(left["clearance"], right["clearance"])


def test_minimum_is_resolved_beyond_the_sampling(symmetric):
    w, x, T = symmetric
    coarse = swing_clearance(w, x, 1.6 * T, samples_per_second=500)["min"]
    fine = swing_clearance(w, x, 1.6 * T, samples_per_second=8000)["min"]
    assert abs(coarse - fine) < 2e-6


def test_kneeless_models_are_refused():
    with pytest.raises(wl.ModelError, match="knee_lock"):
        swing_clearance(wl.models.simplest_walker(), np.zeros(4), 1.0)
