"""Swing-foot clearance: symmetric gaits swing both feet alike; the minimum is resolved
beyond the sampling; kneeless models are refused. Scuffs: a clear gait has none (its heel
strikes are not scuffs), a foot pushed into the ground in mid-swing has one. (The scuffs past
the grazing gait are in test_paper1_studies.py.)"""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.walkers.measures import scuffs, swing_clearance
from walkerlab.hybrid.integrate import integrate
from walkerlab.walkers.model import walker_2d
from walkerlab.walkers.gaits import load_gait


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
    tr = integrate(wl.models.simplest_walker(), [0.2, -0.4, -0.2, 0.0], 0.1)
    with pytest.raises(wl.ModelError, match="knee_lock"):
        scuffs(wl.models.simplest_walker(), tr)


def test_a_clear_gait_has_no_scuffs_and_a_longer_leg_scuffs(symmetric):
    w, x, T = symmetric
    clear = integrate(w, x, 1.6 * T, s0=w.consistent_discrete(x))
    assert len(clear.events.of("touchdown_L0")) and len(clear.events.of("touchdown_R0"))
    assert scuffs(w, clear) == []                 # heel strikes and their bounces are not
    # a left shank 5 mm longer catches the ground in mid-swing (the clearance is ~1-2 cm)
    toe = w.parameter_vector()[w.parameter_index("foot_L0_z")]
    longer = walker_2d(**load_gait("2d_symmetric").parameters, foot_L0_z=toe - 0.005)
    tr = integrate(longer, x, 1.6 * T, s0=longer.consistent_discrete(x), terminal="fall",
                   raise_on_failure=False)
    first = scuffs(longer, tr)[0]
    assert first["side"] == "L" and first["knee_angle"] > 0.3 and first["speed"] > 0
    assert swing_clearance(longer, x, 1.6 * T)["L"][0]["scuffed"]
