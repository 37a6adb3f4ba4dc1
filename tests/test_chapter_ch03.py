"""Chapter 3's verdicts (walkerbook.chapters.ch03_quasiperiodic) on the stored sweeps and the
chapter's live measurements: today's criteria and statuses, and that every verdict can fail."""

import dataclasses

import numpy as np
import pytest
from verdict_checks import assert_breaks, assert_today

import walkerlab as wl
from walkerbook.chapters import ch03_quasiperiodic as ch3
from walkerbook.studies import ch03_quasiperiodic as paper3

#: the criteria of each claim and whether they pass (as the chapter recorded them before
#: the verdicts moved out of the notebook)
TODAY = {
    "P3.torus": ("reproduced", {
        "points on one smooth closed curve (radial fit rms < 1e-6)": True,
        "motion on it conjugate to rotation by rho (conjugacy rms < 1e-6)": True,
        "rotation number converged (5000 vs 20000 iterates < 1e-10)": True,
        "not locked to a rational p/q with q <= 1000 (|rho - p/q| > 1e-9)": True,
        "one zero exponent on the section (|LE| < 1e-3 per period)": True,
        "attracting (second exponent < -0.1 per period)": True,
        "agrees with the probe's rho within 1e-6": True}),
    "P3.grazing": ("reproduced", {
        "apex fit at or above every sampled apex": True,
        "clearance of the section curve vanishes at sigma_g (|h_min| < 1e-8)": True,
        "no impact with the wall 1e-6 above sigma_g": True,
        "impacts with the wall 1e-6 below sigma_g": True,
        "agrees with the probe's 2.161 (within 1e-3)": True}),
    "P3.dmap_prediction": ("partial", {
        "impact speed predicted within 2 % (delta <= 1e-4)": True,
        "one-period jump predicted within 2 % (delta <= 1e-4)": True,
        "phase jump ~ sqrt(delta) (exponent 0.5 +- 0.05)": True,
        "normal part ~ delta (exponent 1 +- 0.05)": True,
        "normal part predicted within 15 % (delta <= 1e-5)": True,
        "D_max linear in delta, simulated and predicted (exponents 1 +- 0.1)": True,
        "D_max predicted within 25 % (delta <= 1e-4)": False,
        "rotation shift predicted within 25 % (1e-5 <= delta <= 1e-3)": True}),
    "P3.lyapunov": ("reproduced", {
        "zero exponent before grazing (|LE1| < 1e-3)": True,
        "locked windows past grazing (LE1 < 0)": True,
        "chaotic windows past grazing (LE1 > 0)": True,
        "transverse exponent barely changed (within 0.03)": True}),
    "P4.circle_map": ("reproduced", {
        "rotation shift within 20 % of the flow's (1e-5 <= delta <= 1e-3)": True,
        "shows locked and chaotic windows, like the flow": True,
        "locked/chaotic classification agrees with the flow at >= 2/3 of the deltas": True}),
    "G.nordmark": ("reproduced", {
        "robust chaos for lambda = 0.8 and 0.9 (exponent > 0 at every mu <= 1e-2)": True,
        "periodic windows for lambda = 0.5": True,
        "periodic for small lambda = 0.2 (exponent < 0 at >= 95 % of mu)": True}),
}

#: the chapter's Lyapunov exponents of the wall-free flow (3000 periods, per period): a
#: minute of integration, so the test uses the chapter's recorded values
EXPONENTS_BEFORE = np.array([0.0, -1.2e-4, -0.76639])


@pytest.fixture(scope="module")
def setup():
    return paper3.grazing_setup()


@pytest.fixture(scope="module")
def sweeps(setup):
    sim = ch3.AttractorSweep.from_stored(paper3.run("paper3-post-grazing"))
    pred = ch3.AttractorSweep.from_stored(paper3.run("paper3-predicted"))
    cs = setup.circle_map.scan(sim.deltas, iterations=20000, transient=3000)
    return sim, pred, cs


@pytest.fixture(scope="module")
def jumps(setup):
    return ch3.Jumps(tuple(paper3.one_iterate_jumps(setup, d)
                           for d in (1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3)))


@pytest.fixture(scope="module")
def nordmark_scans():
    mu = np.geomspace(1e-6, 1e-1, 500)
    return {lam: wl.square_root_map_scan(lam, mu, iterations=6000, transient=2000, keep=120)
            for lam in (0.2, 0.5, 0.8, 0.9)}


def torus(setup, **change):
    z = setup.section[:, :2]
    rho_5000 = wl.rotation_number(z[:5000], setup.curve.center, clockwise=True)
    t = ch3.Torus.from_setup(setup, rho_5000, EXPONENTS_BEFORE)
    return dataclasses.replace(t, **change)


def test_torus_verdict_is_todays(setup):
    assert_today(ch3.torus_verdict(torus(setup)), TODAY)


def test_torus_verdict_can_fail(setup):
    assert_breaks(ch3.torus_verdict(torus(setup, radial_rms=1e-3)),
                  "points on one smooth closed curve (radial fit rms < 1e-6)", TODAY)
    locked = torus(setup, rho=119 / 193, rho_short=119 / 193)
    verdict = ch3.torus_verdict(locked)
    assert not verdict.checks["not locked to a rational p/q with q <= 1000 (|rho - p/q| > 1e-9)"]
    assert verdict.status == "partial"
    assert_breaks(ch3.torus_verdict(torus(setup, exponents=np.array([0.0, -1e-4, -0.05]))),
                  "attracting (second exponent < -0.1 per period)", TODAY)


def grazing(setup, **change):
    dm = setup.dmap(0.0)
    psi = setup.circle_map.psi_g + np.linspace(-1e-4, 1e-4, 2001)
    h_min = min(dm.h_min(x) for x in setup.grazing_curve.state(psi))
    # the impact counts of the chapter's 20000-period runs 1e-6 either side of sigma_g
    args = dict(h_min=h_min, impacts_above=0, impacts_below=11)
    return ch3.grazing_verdict(setup.grazing, **dict(args, **change))


def test_grazing_verdict_is_todays(setup):
    assert_today(grazing(setup), TODAY)


def test_grazing_verdict_can_fail(setup):
    assert_breaks(grazing(setup, impacts_above=3), "no impact with the wall 1e-6 above sigma_g",
                  TODAY)
    assert_breaks(grazing(setup, h_min=-1e-6),
                  "clearance of the section curve vanishes at sigma_g (|h_min| < 1e-8)", TODAY)
    moved = dataclasses.replace(setup.grazing, value=2.17)
    verdict = ch3.grazing_verdict(moved, h_min=0.0, impacts_above=0, impacts_below=11)
    assert not verdict.checks["agrees with the probe's 2.161 (within 1e-3)"]
    assert verdict.status == "partial"


@pytest.mark.slow
def test_dmap_verdict_is_todays(setup, sweeps, jumps):
    sim, pred, _ = sweeps
    assert_today(ch3.dmap_verdict(jumps, sim, pred, setup.rho), TODAY)


@pytest.mark.slow
def test_dmap_verdict_can_fail(setup, sweeps, jumps):
    sim, pred, _ = sweeps
    # today's failing criterion passes when the prediction's D_max is the simulation's ...
    exact = dataclasses.replace(pred, d_max=sim.d_max)
    assert ch3.dmap_verdict(jumps, sim, exact, setup.rho).status == "reproduced"
    # ... and from there a passing one fails when the phase jump grows linearly
    linear = ch3.Jumps(tuple(dict(r, phase_sim=r["delta"]) for r in jumps.rows))
    verdict = ch3.dmap_verdict(linear, sim, exact, setup.rho)
    name = "phase jump ~ sqrt(delta) (exponent 0.5 +- 0.05)"
    assert verdict.checks == {k: k != name for k in TODAY["P3.dmap_prediction"][1]}
    assert verdict.status == "partial"
    # and with today's prediction it fails beside today's failure
    assert not ch3.dmap_verdict(linear, sim, pred, setup.rho).checks[name]


def test_lyapunov_verdict_is_todays(sweeps):
    assert_today(ch3.lyapunov_verdict(EXPONENTS_BEFORE, sweeps[0]), TODAY)


def test_lyapunov_verdict_can_fail(sweeps):
    sim = sweeps[0]
    all_locked = dataclasses.replace(sim, lyapunov=np.column_stack(
        [-np.abs(sim.lyapunov[:, 0]) - 1.0, sim.lyapunov[:, 1]]))
    assert_breaks(ch3.lyapunov_verdict(EXPONENTS_BEFORE, all_locked),
                  "chaotic windows past grazing (LE1 > 0)", TODAY)
    assert_breaks(ch3.lyapunov_verdict(np.array([0.0, 5e-3, -0.76639]), sim),
                  "zero exponent before grazing (|LE1| < 1e-3)", TODAY)


def test_states_classify_within_the_spread(sweeps):
    sim = sweeps[0]
    assert list(sim.states) == ["undecided", "undecided", "chaotic", "locked", "chaotic",
                                "locked", "locked", "undecided", "locked"]
    assert list(ch3.classify([2e-4, -2e-4, 5e-5])) == ["chaotic", "locked", "undecided"]


def test_circle_map_verdict_is_todays(setup, sweeps):
    sim, _, cs = sweeps
    assert_today(ch3.circle_map_verdict(setup.circle_map, cs, sim, setup.rho, 0.002), TODAY)


def test_circle_map_verdict_can_fail(setup, sweeps):
    sim, _, cs = sweeps
    doubled = dict(cs, rotation=setup.rho + 2 * (np.asarray(cs["rotation"]) - setup.rho))
    assert_breaks(ch3.circle_map_verdict(setup.circle_map, doubled, sim, setup.rho, 0.002),
                  "rotation shift within 20 % of the flow's (1e-5 <= delta <= 1e-3)", TODAY)
    locked = dict(cs, lyapunov=-np.ones(len(sim.deltas)))
    verdict = ch3.circle_map_verdict(setup.circle_map, locked, sim, setup.rho, 0.002)
    assert not verdict.checks["shows locked and chaotic windows, like the flow"]
    assert verdict.status != "reproduced"


def test_nordmark_verdict_is_todays(nordmark_scans):
    assert_today(ch3.nordmark_verdict(nordmark_scans), TODAY)


def test_nordmark_verdict_can_fail(nordmark_scans):
    s = nordmark_scans[0.8]
    window = dataclasses.replace(s, lyapunov=np.where(s.mu < 1e-3, -0.1, s.lyapunov))
    assert_breaks(ch3.nordmark_verdict({**nordmark_scans, 0.8: window}),
                  "robust chaos for lambda = 0.8 and 0.9 (exponent > 0 at every mu <= 1e-2)", TODAY)


def test_kick_window_coordinate(setup):
    circle = setup.circle_map
    half = np.sqrt(1e-4 / circle.c)
    u = ch3.kick_window_coordinate(circle, [circle.psi_g, circle.psi_g + half + 1.0,
                                            circle.psi_g + 0.4], 1e-4)
    assert u == pytest.approx([0.0, 1.0])
