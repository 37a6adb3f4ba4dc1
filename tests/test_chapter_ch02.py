"""Chapter 2's verdicts (walkerbook.chapters.ch02_normal_forms) on the stored studies: today's
criteria and statuses, and that every verdict can fail."""

import dataclasses

import numpy as np
import pytest
from verdict_checks import assert_breaks, assert_today

import walkerlab as wl
from walkerbook.chapters import ch02_normal_forms as ch2
from walkerbook.studies import ch02_normal_forms as paper2
from walkerlab.walkers.gaits import load_gait

#: the criteria of each claim and whether they pass on the stored results (as the chapter
#: recorded them before the verdicts moved out of the notebook)
TODAY = {
    "P2.example": ("reproduced", {
        "Example 2 coefficients equal the analytic ones (1e-8)": True,
        "invariant g3 of the conjugated map to 1e-7 after Richardson": True,
        "plain stencils converge at order 2": True,
        "error estimate bounds the actual error (factor 10)": True}),
    "P2.singular_limit": ("reproduced", {
        "heading multiplier tends to the neutral -1: max |lambda + 1| shrinks from w < 0.5 m "
        "to 0.5-2 m to w >= 2 m": True,
        "fast lateral multipliers vanish as the feet widen (< 1e-3 for w >= 2 m)": True,
        "planar block equals the 2D walker's multipliers (1e-6)": True,
        "normal form in eps: odd in the heading, eps-coefficients converge at order 2": True,
        "normal form in an asymmetry parameter mu (stride map)": True}),
    "P2.accuracy": ("partial", {
        "accurate for wide feet: slow multiplier within 1e-6 for 1.5 m <= w <= 4 m": False,
        "accurate for wide feet: drift per step within 10 % for 1.5 m <= w <= 4 m": False,
        "still valid at w = 0.84 m: slow multiplier within 1e-5": False,
        "still valid at w = 0.84 m: drift per step within 25 %": False,
        "fixed point u = 0 of the reduced map is a gait at every width": True,
        "asymmetric walker: drift per stride within 10 % for 1.5 m <= w <= 4 m (mu = 1e-3)": False,
        "asymmetric walker: drift per stride within 25 % at w = 0.84 m (mu = 1e-3)": False,
        "asymmetric walker: straight gait at an angle predicted within 20 %": True,
        "stored results agree with a live recomputation (1e-9)": True}),
}

NAMES = {(1, 0): "u", (0, 1): "δ", (2, 0): "u²", (1, 1): "u δ", (0, 2): "δ²", (3, 0): "u³",
         (2, 1): "u² δ", (1, 2): "u δ²", (0, 3): "δ³"}


@pytest.fixture(scope="module")
def stored():
    res = {name: paper2.run(name) for name in paper2.STUDIES}
    nf = res["paper2-normal-form"]
    cm, eps0 = paper2.manifold(), nf["eps0"]
    acm = paper2.asymmetric_manifold()
    scan = ch2.WidthScan.from_stored(res["paper2-widths"])
    return dict(
        res=res, cm=cm, acm=acm, eps0=eps0, scan=scan,
        grid=ch2.SlowMultiplierGrid.from_stored(res["paper2-slow-multiplier"]),
        terms=ch2.reduced_terms(cm, nf["convergence"], NAMES),
        steps=ch2.HeadingSteps.from_stored(res["paper2-heading-steps"], cm, eps0),
        drift=ch2.AsymmetricDrift.from_stored(res["paper2-asymmetric-drift"], acm, eps0),
        gait=ch2.AsymmetricGait.from_stored(res["paper2-asymmetric-gait"]),
        reference=load_gait("2d_symmetric").multipliers_complex)


@pytest.fixture(scope="module")
def example():
    """The chapter's live Example-2 numbers (polynomial maps: fractions of a second)."""
    ex2, conj = wl.models.thesis_example2, wl.models.conjugated_example2
    dev = []
    for mu in (0.2, 0.5, 0.8):
        cm = wl.centre_manifold(ex2(mu), [0.0, 0.0], order=3, steps=[0.1], levels=3)
        g2, g3 = cm.coefficient((2,))[0], cm.coefficient((3,))[0]
        h2, h3 = cm.manifold[(2,)][1], cm.manifold[(3,)][1]
        dev.append(max(abs(g3 - 1 / (mu - 1)), abs(h2 - 1 / (mu - 1)), abs(g2), abs(h3)))
    mu, exact = 0.5, -2.0
    hs = np.logspace(-3.3, -0.3, 16)[8:]
    err = [abs(wl.centre_manifold(conj(mu), [0.0, 0.0], order=3, steps=[h], levels=1,
                                  normalize=0).coefficient((3,))[0] - exact) for h in hs]
    rich = wl.centre_manifold(conj(mu), [0.0, 0.0], order=3, steps=[0.1], levels=4, normalize=0)
    g3, g3e = rich.coefficient((3,), error=True)
    return dict(max_deviation=max(dev), g3=g3[0], g3_error=g3e[0],
                g2=rich.coefficient((2,))[0], order=wl.power_law_fit(hs, err).exponent,
                exact=exact)


def singular_limit(s, **change):
    args = dict(scan=s["scan"], grid=s["grid"], planar_reference=s["reference"],
                terms=s["terms"], asymmetric_parameters=s["acm"].parameters)
    return ch2.singular_limit_verdict(**dict(args, **change))


def accuracy(s, *, gait=None, max_residual=None, live_difference=0.0):
    lam = ch2.normal_form_multiplier(s["cm"], s["eps0"], 1 / s["scan"].widths)
    acc = ch2.Accuracy.measure(s["scan"], lam, s["steps"], s["drift"], gait or s["gait"])
    return ch2.accuracy_verdict(acc, live_difference=live_difference,
                                max_residual=s["scan"].residual.max() if max_residual is None
                                else max_residual)


def test_example_verdict_is_todays(example):
    assert_today(ch2.example_verdict(**example), TODAY)


def test_example_verdict_can_fail(example):
    assert_breaks(ch2.example_verdict(**dict(example, order=1.0)),
                  "plain stencils converge at order 2", TODAY)
    assert_breaks(ch2.example_verdict(**dict(example, g3_error=1e-10)),
                  "error estimate bounds the actual error (factor 10)", TODAY)


def test_singular_limit_verdict_is_todays(stored):
    assert_today(singular_limit(stored), TODAY)


def test_singular_limit_verdict_can_fail(stored):
    scan = stored["scan"]
    louder = dataclasses.replace(scan, fast=tuple(f * 1e6 for f in scan.fast))
    assert_breaks(singular_limit(stored, scan=louder),
                  "fast lateral multipliers vanish as the feet widen (< 1e-3 for w >= 2 m)", TODAY)
    off = np.asarray(stored["reference"]) + 1e-5
    assert_breaks(singular_limit(stored, planar_reference=off),
                  "planar block equals the 2D walker's multipliers (1e-6)", TODAY)
    even = dict(stored["terms"])
    even[(2, 0)] = dataclasses.replace(even[(2, 0)], value=1.0)
    assert_breaks(singular_limit(stored, terms=even),
                  "normal form in eps: odd in the heading, eps-coefficients converge at order 2",
                  TODAY)
    grid = stored["grid"]
    flat = dataclasses.replace(grid, slow=np.where(grid.widths >= 2.0, -1.1, grid.slow))
    assert_breaks(singular_limit(stored, grid=flat),
                  "heading multiplier tends to the neutral -1: max |lambda + 1| shrinks from "
                  "w < 0.5 m to 0.5-2 m to w >= 2 m", TODAY)


def test_accuracy_verdict_is_todays(stored):
    assert_today(accuracy(stored), TODAY)


def test_accuracy_verdict_can_fail(stored):
    broken = accuracy(stored, live_difference=1e-6, max_residual=1e-6,
                      gait=dataclasses.replace(stored["gait"], failed="Newton diverged"))
    assert broken.status == "not reproduced"
    assert broken.checks == {name: False for name in TODAY["P2.accuracy"][1]}
    one = accuracy(stored, live_difference=1e-6)
    assert not one.checks["stored results agree with a live recomputation (1e-9)"]


def test_views_decode_the_stored_rows(stored):
    scan, steps, gait = stored["scan"], stored["steps"], stored["gait"]
    assert scan.widths.tolist() == list(paper2.WIDTHS)
    assert all(p.dtype.kind == "c" for p in scan.planar)
    row = next(r for r in stored["res"]["paper2-heading-steps"]["rows"]
               if r["foot_half_width"] == 0.84 and r["u"] == 0.1)
    assert steps.heading_after_at(0.84, 0.1) == row["heading_after"]
    assert gait.failed is None and gait.multipliers.dtype.kind == "c"
    assert np.isinf(dataclasses.replace(gait, failed="x").relative_error)
