"""The walkers' ground law over whole strides of stored gaits: the normal force never pulls
a foot point into the ground, and the tangential force (anchor spring and damper) takes
energy over a stride, it never gives it.

These are properties of the present law (thesis eq. 3.38 with no damping in rebound); a
friction limit at the feet (the stick–slip law of walkerlab.mechanics.friction) must keep
them."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.walkers.gaits import load_gait


def _stride_forces(name, samples=8001):
    rec = load_gait(name)
    walker = rec.walker()
    x0 = np.array(rec.x)
    period = rec.period * (2 if rec.symmetric else 1)
    t = np.linspace(0.0, period, samples)
    tr = wl.integrate(walker, x0, period, s0=walker.consistent_discrete(x0), t_eval=t)
    m = 2 * walker.points_per_foot
    normal, tangential_power = [], np.zeros(t.size)
    for j, (x, s) in enumerate(zip(tr.x_eval, tr.s_eval)):
        F = walker.ground_reactions(x, s, tr.p)
        _, vel = walker.foot_points(x, tr.p)
        contact = s[:m] != 0
        normal.extend(F[contact, 2])
        tangential_power[j] = np.sum(F[:, 0] * vel[:, 0] + F[:, 1] * vel[:, 1])
    return np.array(normal), np.trapezoid(tangential_power, t), walker


@pytest.mark.parametrize("name", ["2d_symmetric", "2d_limping", "3d_heels"])
def test_the_ground_never_pulls_and_its_tangential_force_takes_energy(name):
    normal, work, walker = _stride_forces(name)
    assert walker.default_parameters()[walker.parameter_index("c_ground_rebound")] == 0.0
    assert normal.size > 1000                     # contact samples
    assert normal.min() >= 0.0
    # the anchor spring's energy is lost at lift-off and the damper dissipates: over the
    # stride the tangential force does negative work, about 0.1 J, not a rounding error
    assert work < -0.05
