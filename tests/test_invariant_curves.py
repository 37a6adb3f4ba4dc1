"""Invariant curves and rotation numbers: rigid rotations seen through known, nonlinear
parameterisations (closed forms), and the stroboscopic samples of a linear forced
oscillator against its closed-form solution."""

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.analysis.invariant_curves import angular_gaps
from walkerlab.errors import ModelError

GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0


def curve_point(psi):
    """A star-shaped curve with a nonlinear parameterisation (the conjugacy)."""
    phi = 2 * np.pi * psi + 0.3 * np.sin(2 * np.pi * psi)       # angle, monotone in psi
    rho = 1.0 + 0.2 * np.cos(3 * phi)
    return np.stack([0.5 + rho * np.cos(phi), -0.2 + rho * np.sin(phi)], axis=-1)


def rotated_orbit(n, rho=GOLDEN):
    return curve_point(np.mod(np.arange(n) * rho, 1.0))


def test_weighted_rotation_number_converges_far_faster_than_the_mean():
    orbit = rotated_orbit(4000)
    weighted = wl.rotation_number(orbit, [0.5, -0.2])
    plain = wl.rotation_number(orbit, [0.5, -0.2], weighted=False)
    assert abs(weighted - GOLDEN) < 1e-12
    assert 1e-7 < abs(plain - GOLDEN) < 1e-3          # the plain mean is only O(1/N)
    # the clockwise reading of the same orbit is the complementary rotation
    assert abs(wl.rotation_number(orbit, [0.5, -0.2], clockwise=True) - (1 - GOLDEN)) < 1e-12


def test_fitted_curve_has_tiny_residual_and_first_order_normal_distance():
    orbit = rotated_orbit(3000)
    curve = wl.fit_invariant_curve(orbit, harmonics=30, center=[0.5, -0.2])
    assert curve.rms_residual < 1e-12
    phi = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    assert np.allclose(curve.radius(phi), 1.0 + 0.2 * np.cos(3 * phi), atol=1e-11)
    # push points a distance d along the outward normal: the distance reads d
    pts = curve.point(phi)
    k = 1e-6
    t = (curve.point(phi + k) - curve.point(phi - k)) / (2 * k)
    normal = np.stack([t[:, 1], -t[:, 0]], axis=1) / np.linalg.norm(t, axis=1)[:, None]
    d = 1e-5
    assert np.allclose(curve.normal_distance(pts + d * normal), d, rtol=1e-3)
    assert np.allclose(curve.normal_distance(pts - d * normal), -d, rtol=1e-3)


def test_rotation_curve_recovers_the_conjugacy_and_its_tangent():
    orbit = rotated_orbit(3000)
    rc = wl.fit_rotation_curve(orbit, GOLDEN, harmonics=40)
    assert rc.rms_residual < 1e-10
    psi = np.linspace(0, 1, 37, endpoint=False)
    assert np.allclose(rc.state(psi), curve_point(psi), atol=1e-9)
    k = 1e-6
    fd = (curve_point(psi + k) - curve_point(psi - k)) / (2 * k)
    assert np.allclose(rc.tangent(psi), fd, rtol=1e-6, atol=1e-6)
    assert np.allclose(rc.phase_of(curve_point(psi)), psi, atol=1e-7)
    # a wrong rotation number gives a residual growing with the orbit length
    bad = wl.fit_rotation_curve(orbit, GOLDEN + 1e-6, harmonics=40)
    assert bad.rms_residual > 1e3 * rc.rms_residual


def test_gaps_distinguish_quasiperiodic_from_periodic_orbits():
    quasi = [angular_gaps(rotated_orbit(n), [0.5, -0.2]) for n in (1000, 8000)]
    periodic = [angular_gaps(rotated_orbit(n, 3 / 7), [0.5, -0.2]) for n in (1000, 8000)]
    assert max(quasi) < 10 and abs(quasi[1] - quasi[0]) < 5
    assert periodic[1] > 6 * periodic[0]


def test_bad_inputs_raise():
    with pytest.raises(ModelError, match="too few"):
        wl.fit_invariant_curve(rotated_orbit(20), harmonics=10)
    half = curve_point(np.linspace(0, 0.5, 400))
    with pytest.raises(ModelError, match="angular gap"):
        wl.fit_invariant_curve(half, harmonics=5, center=[0.5, -0.2])
    with pytest.raises(ModelError):
        wl.fit_rotation_curve(rotated_orbit(10), GOLDEN)


def test_stroboscopic_samples_of_a_linear_forced_oscillator():
    # eps = 0 and the wall far away: x'' + x = A cos(omega t), solvable in closed form
    A, om = 0.3, 1.618
    system = wl.models.van_der_pol_impact(eps=0.0, A=A, omega=om, sigma=50.0)
    x0 = np.array([1.0, 0.5, 0.0])
    T = 2 * np.pi / om
    samples, traj = wl.stroboscopic_samples(system, x0, T, 40, transient=3, phase="theta")
    Ap = A / (1 - om ** 2)
    C, D = x0[0] - Ap, x0[1]
    t = T * np.arange(4, 44)
    exact = C * np.cos(t) + D * np.sin(t) + Ap * np.cos(om * t)
    assert np.allclose(samples[:, 0], exact, atol=1e-8)
    assert np.all((samples[:, 2] >= 0) & (samples[:, 2] < 2 * np.pi))
    assert np.allclose(np.exp(1j * samples[:, 2]), 1.0, atol=1e-9)   # the section phase 0
    assert not len(traj.events.of("impact"))
    with pytest.raises(ModelError):
        wl.stroboscopic_samples(system, x0, T, 0)
