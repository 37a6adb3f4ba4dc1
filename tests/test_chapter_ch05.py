"""Chapter 05's verdicts (walkerbook.chapters.ch05_gait_control): on the stored studies they give
today's statuses and criteria, and each can fail.

The live values a verdict takes besides the stored studies (the designs and walks) are taken
from the stored studies too: the notebook checks that its live designs and walks equal them.
"""

import dataclasses

import numpy as np
import pytest

from walkerlab.walkers.foot_control import SwitchAudit
from walkerbook.chapters import ch05_gait_control as ch05
from walkerbook.studies import ch05_gait_control as paper6
from walkerlab.io import stored_complex


def _failed(verdict):
    return [c.name for c in verdict.criteria if not c.passed]


@pytest.fixture(scope="module")
def raw():
    return {n: paper6.run(f"paper6-gain-{n}") for n in ("A", "C", "3d")}


@pytest.fixture(scope="module")
def stored(raw):
    return {n: ch05.GainStudy.from_stored(d) for n, d in raw.items()}


@pytest.fixture(scope="module")
def live(raw, stored):
    return {n: ch05.LiveDesign(stored_complex(raw[n]["open_loop"]), s.predicted[s.design],
                               s.controlled_distance, True) for n, s in stored.items()}


def test_gain_study_view(stored):
    A = stored["A"]
    assert A.design == 3 and A.measured.dtype == complex and A.measured.shape == (6, 14)
    assert A.step_distances[1:] == list(A.step_check.values())
    assert A.free_leaves and not A.free_error and stored["C"].free_error      # A drifts to another gait, C falls
    assert stored["3d"].kick == 0.01


def test_stabilize_2d_today(stored, live):
    v = ch05.stabilize_2d(stored, live)
    assert v.claim == "P6.stabilize2d" and v.status == "reproduced"
    assert [c.name for c in v.criteria] == [
        "both gaits highly unstable (|mu| > 1.5)",
        "measured multipliers agree with predicted (< 0.001, 4 largest, every gain)",
        "measurement at least 10x closer to the prediction at the chosen step than at the default",
        "controlled walks converge (< 0.1 x kick)",
        "without control the same starts leave the gait",
        "live designs and walks equal the stored ones (rtol 1e-9)"]
    assert all(c.value for c in v.criteria)


def test_stabilize_2d_can_fail(stored, live):
    v = ch05.stabilize_2d(stored, {**live, "C": dataclasses.replace(live["C"], matches_stored=False)})
    assert _failed(v) == ["live designs and walks equal the stored ones (rtol 1e-9)"] and v.status == "partial"
    mild = dataclasses.replace(live["A"], open_loop=live["A"].open_loop / 2)
    assert _failed(ch05.stabilize_2d(stored, {**live, "A": mild})) == ["both gaits highly unstable (|mu| > 1.5)"]
    stays = dataclasses.replace(stored["A"], free_distance=stored["A"].free_distance * 0)
    assert _failed(ch05.stabilize_2d({**stored, "A": stays}, live)) == ["without control the same starts leave the gait"]


def test_stabilize_3d_today(stored, live):
    v = ch05.stabilize_3d(stored["3d"], live["3d"])
    assert v.status == "reproduced" and len(v.criteria) == 7
    assert "in 30 strides" in v.ours


def test_stabilize_3d_can_fail(stored, live):
    s = stored["3d"]
    coarse = dataclasses.replace(s, step_check={**s.step_check, "6e-06": 5 * s.distance[s.design]})
    v = ch05.stabilize_3d(coarse, live["3d"])
    assert _failed(v) == ["measurement at least 10x closer to the prediction at the chosen step than at "
                          "the default"] and v.status == "partial"
    diverging = dataclasses.replace(live["3d"], walk=live["3d"].walk[::-1])
    assert _failed(ch05.stabilize_3d(s, diverging)) == ["controlled walk converges (< 0.1 x kick)"]


# --- P6.switch: a run shaped like today's (limping -> symmetric at 8 -> limping at 30, 70) ------

def _switch_run(**change):
    k = np.arange(71)
    to_sym = np.where(k < 8, 0.06, 0.06 * 0.3 ** (k - 8.0))
    to_sym[31:] = 0.06
    to_limp = np.where(k < 30, 0.06 - 1e-9 * k, 0.06 * 0.5 ** (k - 30.0))
    released = 0.06 * 0.94 ** np.arange(41)
    fields = dict(to_symmetric=to_sym, to_limping=to_limp, released=released,
                  turns=np.full(70, 0.004), completed=True, on=8, back=30, end=70)
    fields.update(change)
    return ch05.GaitSwitch(**fields)


def test_gait_switch_view():
    run = _switch_run()
    assert run.reach_symmetric == 6 and run.stays_symmetric      # 0.06 * 0.3**6 < 1e-4
    assert run.reach_limping == 10 and run.reach_released is None


def test_switch_reproduced_and_can_fail():
    assert ch05.switch(_switch_run(), paper6.LIMIT).status == "reproduced"
    v = ch05.switch(_switch_run(turns=np.full(70, paper6.LIMIT)), paper6.LIMIT)
    assert _failed(v) == ["the laws never saturate (the linear regime of the design)"] and v.status == "partial"
    slow = _switch_run(released=0.06 * 0.2 ** np.arange(41))
    assert _failed(ch05.switch(slow, paper6.LIMIT)) == [
        "the limping law brings it back faster than switching the control off"]


def test_first_within():
    assert ch05.first_within([1.0, 1e-3, 1e-5, 1e-6]) == 2 and ch05.first_within([1.0]) is None


# --- P6.no_work: the stored audits of the long walks ----------------------------------------

@pytest.fixture(scope="module")
def audits(raw):
    return {f"gait {n}": SwitchAudit(**{k: np.asarray(v) for k, v in raw[n]["audit"].items()})
            for n in ("A", "C", "3d")}


def test_no_work_today(audits):
    v = ch05.no_work(audits)
    assert v.status == "reproduced" and "switches in three runs" in v.ours
    assert [c.name for c in v.criteria] == [
        "every turned foot point is in the air just before and just after each turn",
        "no turn makes or breaks a contact"]


def test_no_work_can_fail(audits):
    a = audits["gait A"]
    touching = dataclasses.replace(a, clearance_after=np.r_[a.clearance_after[:-1], -1e-4])
    v = ch05.no_work({**audits, "gait A": touching})
    assert _failed(v) == ["every turned foot point is in the air just before and just after each turn"]
    assert v.status == "partial"
    contact = dataclasses.replace(a, contact_change=np.r_[a.contact_change[:-1], True])
    assert _failed(ch05.no_work({**audits, "gait A": contact})) == ["no turn makes or breaks a contact"]


# --- the stored basin slice -------------------------------------------------------------------

def test_recovery_slice_view():
    basin = ch05.RecoverySlice.from_stored(paper6.run("paper6-basin-A"))
    assert basin.converged.shape == (21, 21)
    cells = basin.probe_cells()
    assert len(cells) == 3 and basin.returns[cells[0]] == basin.returns.max()
    assert not basin.converged[cells[2]]
    band = basin.band()
    assert band.width >= band.cell and band.reach_u9 > 0
    rec = np.argwhere(basin.converged)
    assert band.slope == pytest.approx(np.polyfit(basin.du1[rec[:, 1]], basin.du9[rec[:, 0]], 1)[0], rel=1e-12)
