"""Chapter 04's verdicts (walkerbook.chapters.ch04_discontinuity_control): on the stored basins
and on the chapter's own simulations they give today's statuses and criteria, and each can fail."""

import dataclasses

import numpy as np
import pytest

from walkerlab import control as C
from walkerbook.chapters import ch04_discontinuity_control as ch04
from walkerbook.studies import ch04_discontinuity_control as paper5

# The chapter's live root-locus and trap-table numbers (notebook 04, this code): measuring
# them takes 36 central-difference Jacobians, which test_control.py checks on its own.
WORST = {"printer, unstable motion": 4.2e-9, "printer, stable motion": 9.3e-10,
         "hopper, unstable hop": 1.9e-7, "hopper, stable hop": 2.5e-8,
         "trap (corrected prediction)": 3.7e-7}
NAIVE_GAP, B_ERROR = 1.17, 3.0e-9


def _names(verdict):
    return [c.name for c in verdict.criteria]


def _failed(verdict):
    return [c.name for c in verdict.criteria if not c.passed]


# --- P5.predicted_multipliers ----------------------------------------------------------------

def test_predicted_multipliers_today():
    v = ch04.predicted_multipliers(WORST, NAIVE_GAP, B_ERROR, gains=9)
    assert v.claim == "P5.predicted_multipliers" and v.status == "reproduced"
    assert _names(v) == ["printer loci agree (< 1e-6)", "hopper loci agree (< 1e-6)",
                         "with a hidden state, the corrected prediction agrees (< 1e-6)",
                         "the naive prediction is measurably wrong there (> 0.1)",
                         "b equals the response of simulated returns (< 1e-6)"]
    assert all(c.value for c in v.criteria)
    assert "3.7e-07 over 4 root loci of 9 gains" in v.ours


def test_predicted_multipliers_can_fail():
    v = ch04.predicted_multipliers({**WORST, "hopper, stable hop": 2e-6}, NAIVE_GAP, B_ERROR, 9)
    assert _failed(v) == ["hopper loci agree (< 1e-6)"] and v.status == "partial"
    v = ch04.predicted_multipliers(WORST, 0.05, B_ERROR, 9)
    assert _failed(v) == ["the naive prediction is measurably wrong there (> 0.1)"]


def test_trap_gaps():
    trap = {("ball", "naive (A, b only)"): dict(err=1e-9, naive=[0.2, -0.1], meas=[-1.37, 1.32]),
            ("ball", "augmented state"): dict(err=4e-7, naive=[-2.4, 0.1], meas=[0.2, -0.1])}
    corrected, naive = ch04.trap_gaps(trap)
    assert corrected == 4e-7 and naive == pytest.approx(1.17)


# --- P5.stabilize and P5.switching: the chapter's simulations --------------------------------

@pytest.fixture(scope="module")
def printer():
    pr = paper5.printer()
    return pr, pr.cmap.linearise(pr.unstable), pr.cmap.linearise(pr.stable)


@pytest.fixture(scope="module")
def hoppers():
    h20, h26 = paper5.hopper(20.0), paper5.hopper(26.5)
    return h20, h26, h26.cmap.linearise(h26.orbit), h20.cmap.linearise(h20.orbit)


def _transient(cmap, orbit, law, dz, window):
    on = C.simulate_control(cmap, orbit.z + dz, 25, law)
    off = C.simulate_control(cmap, orbit.z + dz, 25, None)
    return ch04.Transient(on.distance(orbit.z), off.distance(orbit.z), window)


@pytest.fixture(scope="module")
def transients(printer, hoppers):
    pr, lin_u, lin_s = printer
    h20, h26, lin_hu, lin_hs = hoppers
    return (_transient(pr.cmap, pr.unstable, C.place_multipliers(lin_u, [0.3, -0.2]), [0.01, -0.01], (8, 12)),
            _transient(pr.cmap, pr.stable, C.place_multipliers(lin_s, [1.3, 0.2]), [1e-4, 0.0], (16, 20)),
            _transient(h26.cmap, h26.orbit, C.place_multipliers(lin_hu, [0.3, -0.2, 0.1]), [2e-3, 0, 0, 0], (8, 12)),
            _transient(h20.cmap, h20.orbit, C.place_multipliers(lin_hs, [1.3, 0.2, 0.1]), [1e-5, 0, 0, 0], (16, 20)))


def test_stabilize_today(transients):
    v = ch04.stabilize(*transients)
    assert v.status == "reproduced"
    assert _names(v) == ["printer unstable motion stabilised", "printer stable motion destabilised",
                         "hopper unstable hop stabilised", "hopper stable hop destabilised"]
    assert transients[0].rate == pytest.approx(0.3013, abs=1e-4)
    assert transients[1].rate == pytest.approx(1.3010, abs=1e-4)


def test_stabilize_can_fail(transients):
    pu, ps, hu, hs = transients
    still_decaying = dataclasses.replace(ps, controlled=ps.uncontrolled)    # no destabilisation
    v = ch04.stabilize(pu, still_decaying, hu, hs)
    assert _failed(v) == ["printer stable motion destabilised"] and v.status == "partial"
    stable_anyway = dataclasses.replace(hu, uncontrolled=hu.controlled)     # nothing to stabilise
    assert _failed(ch04.stabilize(pu, ps, stable_anyway, hs)) == ["hopper unstable hop stabilised"]


@pytest.fixture(scope="module")
def switches(printer, hoppers):
    pr, lin_u, lin_s = printer
    h20, h26, lin_hu, _ = hoppers
    to_u = C.place_multipliers(lin_u, [0.3, -0.2], limit=0.1)
    to_s = C.place_multipliers(lin_s, [0.2, 0.1], limit=0.1)
    sw = C.simulate_control(pr.cmap, pr.stable.z, 70, lambda k: None if k < 10 else (to_u if k < 40 else to_s))
    z2 = C.simulate_control(h26.cmap, h26.orbit.z + [1e-3, 0, 0, 0], 150, None).z[-1]
    law = C.place_multipliers(lin_hu, [0.3, -0.2, 0.1], limit=0.01)
    hsw = C.simulate_control(h26.cmap, z2, 200, lambda k: law if 20 <= k < 60 else None)
    return sw.distance(pr.unstable.z), sw.distance(pr.stable.z), hsw.z, hsw.distance(h26.orbit.z)


def test_switching_today(switches):
    to_u, to_s, hop_z, hop_d = switches
    v = ch04.switching(to_u, to_s, 40, hop_z, hop_d, 20, 60)
    assert v.status == "reproduced"
    assert _names(v) == ["printer: to the unstable motion", "printer: back to the stable motion",
                         "hopper: period-2 hop to the period-1 hop", "hopper: back to period 2 when released"]


def test_switching_can_fail(switches):
    to_u, to_s, hop_z, hop_d = switches
    v = ch04.switching(to_u, to_s, 5, hop_z, hop_d, 20, 60)      # before the law is on
    assert _failed(v) == ["printer: to the unstable motion"] and v.status == "partial"
    held = np.vstack([hop_z[:60], np.repeat(hop_z[59:60], len(hop_z) - 60, axis=0)])   # never released
    assert _failed(ch04.switching(to_u, to_s, 40, held, hop_d, 20, 60)) == ["hopper: back to period 2 when released"]


def test_is_period_two():
    z = np.array([[0.0], [1.0]] * 5)
    assert ch04.is_period_two(z, 9) and not ch04.is_period_two(np.zeros((10, 1)), 9)


# --- P5.basin: the stored grids ---------------------------------------------------------------

@pytest.fixture(scope="module")
def slices():
    return ch04.basin_slices(paper5.run("paper5-printer-basins"), paper5.run("paper5-hopper-basins"))


LIVE = {"printer, gap ±0.02": (8, 8), "printer, no control": (8, 8), "hopper, pad ±2 mm": (8, 8)}


def test_basin_slices_view(slices):
    assert [s.limit for s in slices] == [None, 0.02, 0.1, 0.002, 0.01]
    assert [round(s.fraction, 3) for s in slices] == [0.785, 0.129, 0.997, 0.280, 0.976]
    picks = slices[1].sample(8)
    assert len(picks) == 8 and sum(bool(slices[1].grid[p]) for p in picks) == 4


def test_basin_today(slices):
    v = ch04.basin(slices, LIVE)
    assert v.status == "reproduced"
    assert _names(v) == ["the grid cell of every controlled motion is attracted",
                         "with the wider actuator range its 3x3 grid neighbourhood is attracted",
                         "a limited actuator shrinks the basin (both models)",
                         "live points agree with the stored grids"]
    assert "(51x51 printer, 41x41 hopper), 24 points recomputed live" in v.evidence


def test_basin_can_fail(slices):
    v = ch04.basin(slices, {**LIVE, "hopper, pad ±2 mm": (7, 8)})
    assert _failed(v) == ["live points agree with the stored grids"] and v.status == "partial"
    narrow = slices[1]
    swapped = [slices[0], dataclasses.replace(narrow, limit=0.2), *slices[2:]]   # the narrow range as the wider one
    failed = _failed(ch04.basin(swapped, LIVE))
    assert "a limited actuator shrinks the basin (both models)" in failed
    lost = [*slices[:3], dataclasses.replace(slices[3], grid=np.zeros_like(slices[3].grid)), slices[4]]
    assert "the grid cell of every controlled motion is attracted" in _failed(ch04.basin(lost, LIVE))
